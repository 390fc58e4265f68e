// The viewer's episode list (GET /api/episodes, the rows of `uavfarm episodes`) on a journal of
// 10 000 episodes whose results carry realistic iterations — three per episode, each with a
// 2 KB reply, 1.5 KB of code, a 40-call trace with 200 samples and an observation — so that
// what the list must not parse is there to be (not) parsed. Target: ≤ 200 ms per answer.
#include <filesystem>

#include "absl/strings/str_cat.h"
#include "benchmark/benchmark.h"
#include "coordinator/journal.h"
#include "coordinator/viewer/viewer_data.h"
#include "tests/common/unix_time.h"

namespace uavfarm {
namespace {

constexpr int kEpisodes = 10000;

v1::EpisodeResult Result(const v1::EpisodeSpec& e) {
  v1::EpisodeResult r;
  r.set_episode_id(e.episode_id());
  r.set_sweep_id(e.sweep_id());
  r.set_status(v1::EPISODE_DONE);
  for (int it = 0; it < 3; ++it) {
    v1::IterationRecord* rec = r.add_iterations();
    rec->set_iteration(it);
    rec->set_generator_reply(std::string(2000, 'r'));
    rec->set_code(std::string(1500, 'c'));
    rec->set_observation(std::string(600, 'o'));
    rec->set_evaluator_reply("NO. Action 3 turns the wrong way.");
    for (int k = 0; k < 40; ++k) {
      v1::SkillCall* call = rec->mutable_trace()->add_calls();
      call->set_name("fly_to");
      call->set_args("[x, y, z]");
      call->mutable_after()->set_x(k);
    }
    for (int k = 0; k < 200; ++k) {
      v1::TraceSample* s = rec->mutable_trace()->add_samples();
      s->set_t(0.1 * k);
      s->mutable_state()->set_x(k);
    }
  }
  for (int cap : {0, 3, 6}) {
    v1::CapResult* c = r.add_caps();
    c->set_cap(cap);
    c->set_completeness(0.75);
    c->set_tokens(12000);
  }
  return r;
}

coordinator::Journal* BigJournal() {
  static coordinator::Journal* journal = [] {
    const std::string path =
        (std::filesystem::temp_directory_path() / "viewer-bench.db").string();
    for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(path + suffix);
    coordinator::Journal* j = coordinator::Journal::Open(path)->release();
    v1::SweepSpec spec;
    spec.set_name("bench");
    for (int cap : {0, 3, 6}) spec.add_iteration_caps(cap);
    std::vector<v1::EpisodeSpec> episodes;
    for (int i = 0; i < kEpisodes; ++i) {
      v1::EpisodeSpec e;
      e.set_episode_id(absl::StrCat("ep", i));
      e.set_sweep_id("bench-1");
      e.set_suite("clgsce/advanced");
      e.mutable_task()->set_id(absl::StrCat("advanced/", i % 20 + 1));
      e.mutable_task()->set_text(std::string(300, 't'));
      e.mutable_method()->set_name(i % 2 ? "clgsce" : "gsce");
      e.mutable_evaluator_config()->set_name("4");
      e.set_repetition(i / 40);
      e.set_iteration_cap(6);
      for (int cap : {0, 3, 6}) e.add_report_caps(cap);
      episodes.push_back(std::move(e));
    }
    (void)j->CreateSweep("bench-1", spec, episodes, At(1));
    auto leases = j->Lease("w", kEpisodes, At(2), absl::Seconds(600));
    for (const auto& l : *leases) (void)j->Commit(l.lease_id, Result(l.episode), At(3));
    return j;
  }();
  return journal;
}

void BM_ViewerEpisodeList10k(benchmark::State& state) {
  coordinator::Journal* journal = BigJournal();
  absl::StatusOr<coordinator::SweepRow> sweep = journal->GetSweep("bench-1");
  if (!sweep.ok()) {
    state.SkipWithError("no sweep");
    return;
  }
  size_t bytes = 0;
  for (auto _ : state) {
    coordinator::EpisodeFilter filter;
    absl::StatusOr<nlohmann::ordered_json> doc =
        coordinator::EpisodeListDocument(*journal, *sweep, filter);
    if (!doc.ok() || (*doc)["episodes"].size() != kEpisodes) {
      state.SkipWithError("list failed");
      return;
    }
    bytes = doc->dump().size();
  }
  state.counters["episodes"] = kEpisodes;
  state.counters["response_MB"] = static_cast<double>(bytes) / 1e6;
}
BENCHMARK(BM_ViewerEpisodeList10k)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(5);

// Where the list's time goes: the journal reads it is made of.
void BM_JournalReads10k(benchmark::State& state) {
  coordinator::Journal* journal = BigJournal();
  for (auto _ : state) {
    switch (state.range(0)) {
      case 0: benchmark::DoNotOptimize(journal->Episodes("bench-1")->size()); break;
      case 1: benchmark::DoNotOptimize(journal->EpisodeStates("bench-1")->size()); break;
      case 2: benchmark::DoNotOptimize(journal->ResultSummaries("bench-1")->size()); break;
    }
  }
  state.SetLabel(state.range(0) == 0 ? "Episodes" : state.range(0) == 1 ? "EpisodeStates"
                                                                         : "ResultSummaries");
}
BENCHMARK(BM_JournalReads10k)->DenseRange(0, 2)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(5);

}  // namespace
}  // namespace uavfarm

BENCHMARK_MAIN();
