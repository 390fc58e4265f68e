// The dry-run estimate: who gets which calls, what they cost, how long the limits make them
// take, and that it neither calls a provider nor leaves anything behind.
#include "coordinator/dry_run.h"

#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include "absl/strings/str_cat.h"
#include "coordinator/embedded.h"
#include "coordinator/journal.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "llm_gateway/cache.h"

namespace uavfarm::coordinator {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::StartsWith;

fs::path FreshDir(const std::string& name) {
  const fs::path dir = fs::path(::testing::TempDir()) / absl::StrCat("dry_run_test-", name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

bool Empty(const fs::path& dir) { return fs::is_empty(dir); }

// Three advanced tasks, one repetition, cap 2: GSCE and Self-Refine on profile "a", CLGSCE
// generating on "a" and evaluated on "b".
v1::SweepSpec Spec() {
  v1::SweepSpec spec;
  spec.set_name("dry");
  v1::SuiteRef* suite = spec.add_suites();
  suite->mutable_clgsce()->set_directory(UAVFARM_CLGSCE_DIR);
  suite->mutable_clgsce()->set_set("advanced");
  spec.set_task_filter("1-3");
  spec.add_methods()->set_name("gsce");
  spec.add_methods()->set_name("self_refine");
  v1::MethodSpec* clgsce = spec.add_methods();
  clgsce->set_name("clgsce");
  clgsce->set_evaluator_profile("b");
  spec.set_repetitions(1);
  spec.add_iteration_caps(2);
  spec.set_seed(5);
  spec.set_generator_profile("a");
  spec.set_evaluator_profile("a");
  return spec;
}

v1::ModelProfile* AddProfile(v1::GatewayConfig* config, const std::string& name, double in,
                             double out, double rpm) {
  v1::ModelProfile* p = config->add_profiles();
  p->set_name(name);
  p->set_provider("openai");
  p->set_base_url("http://127.0.0.1:9/v1");  // Never contacted.
  p->set_model(name);
  p->set_usd_per_mtok_input(in);
  p->set_usd_per_mtok_output(out);
  p->set_rpm(rpm);
  p->set_tpm(1e9);
  p->set_max_concurrency(16);
  return p;
}

v1::GatewayConfig TwoProfiles() {
  v1::GatewayConfig config;
  AddProfile(&config, "a", 1, 4, 6);  // 6 calls per minute: the binding limit.
  AddProfile(&config, "b", 2, 8, 1000);
  return config;
}

const ProfileEstimate* Find(const SweepEstimate& e, const std::string& name) {
  for (const ProfileEstimate& p : e.profiles) {
    if (p.name == name) return &p;
  }
  return nullptr;
}

struct Expected {
  int64_t generator = 0, evaluator = 0, self_evaluator = 0, prompt = 0, completion = 0;
};

// What the same sweep does on the synthetic LLM, attributed by hand from its results.
std::map<std::string, Expected> SyntheticRun(const v1::SweepSpec& spec, const fs::path& root) {
  EmbeddedOptions options;
  options.run_root = root.string();
  options.progress = nullptr;
  options.preflight = false;
  absl::StatusOr<EmbeddedResult> run = RunEmbedded(spec, options);  // All on "synthetic".
  EXPECT_TRUE(run.ok()) << run.status();
  if (!run.ok()) return {};
  auto journal = Journal::Open(run->run_dir + "/journal.db");
  EXPECT_TRUE(journal.ok());
  auto episodes = (*journal)->Episodes(run->sweep_id);
  auto results = (*journal)->Results(run->sweep_id);
  std::map<std::string, std::string> method_of;
  for (const v1::EpisodeSpec& e : *episodes) method_of[e.episode_id()] = e.method().name();
  std::map<std::string, Expected> expected;
  for (const v1::EpisodeResult& r : *results) {
    const std::string& method = method_of[r.episode_id()];
    for (const v1::IterationRecord& it : r.iterations()) {
      Expected& a = expected["a"];
      ++a.generator;
      a.prompt += it.generator_usage().prompt_tokens();
      a.completion += it.generator_usage().completion_tokens();
      if (it.evaluator_model().empty()) continue;
      Expected& judge = expected[method == "clgsce" ? "b" : "a"];
      ++(method == "self_refine" ? judge.self_evaluator : judge.evaluator);
      judge.prompt += it.evaluator_usage().prompt_tokens();
      judge.completion += it.evaluator_usage().completion_tokens();
    }
  }
  return expected;
}

TEST(DryRunTest, CallsAndTokensPerProfileAreTheSyntheticRunsAttributedToTheRealProfiles) {
  const fs::path scratch = FreshDir("scratch");
  EstimateOptions options;
  options.scratch_dir = scratch.string();
  absl::StatusOr<SweepEstimate> e = EstimateSweep(Spec(), TwoProfiles(), options);
  ASSERT_TRUE(e.ok()) << e.status();
  const std::map<std::string, Expected> expected = SyntheticRun(Spec(), FreshDir("synthetic"));

  EXPECT_EQ(e->episodes, 9);
  EXPECT_EQ(e->failed_episodes, 0);
  ASSERT_EQ(e->profiles.size(), 2u);
  int64_t calls = 0;
  for (const char* name : {"a", "b"}) {
    SCOPED_TRACE(name);
    const ProfileEstimate* p = Find(*e, name);
    ASSERT_NE(p, nullptr);
    const Expected& x = expected.at(name);
    EXPECT_EQ(p->generator_calls, x.generator);
    EXPECT_EQ(p->evaluator_calls, x.evaluator);
    EXPECT_EQ(p->self_evaluator_calls, x.self_evaluator);
    EXPECT_EQ(p->prompt_tokens, x.prompt);
    EXPECT_EQ(p->completion_tokens, x.completion);
    EXPECT_EQ(p->cached_replies, 0);
    EXPECT_GT(p->latency_s, 0);
    calls += p->calls();
  }
  EXPECT_EQ(e->calls, calls);
  // "b" only judges CLGSCE; Self-Refine's judgements are the generator's.
  EXPECT_EQ(Find(*e, "b")->generator_calls, 0);
  EXPECT_GT(Find(*e, "b")->evaluator_calls, 0);
  EXPECT_GT(Find(*e, "a")->self_evaluator_calls, 0);
  EXPECT_EQ(Find(*e, "b")->self_evaluator_calls, 0);
  // Nothing is left of the synthetic run.
  EXPECT_TRUE(Empty(scratch));
}

TEST(DryRunTest, PriceIsTokensTimesTheProfilesPricesAndTheRpmLimitSetsTheWallTime) {
  absl::StatusOr<SweepEstimate> e = EstimateSweep(Spec(), TwoProfiles(), {});
  ASSERT_TRUE(e.ok()) << e.status();
  const ProfileEstimate& a = *Find(*e, "a");
  const ProfileEstimate& b = *Find(*e, "b");
  EXPECT_DOUBLE_EQ(a.usd, (a.prompt_tokens * 1.0 + a.completion_tokens * 4.0) / 1e6);
  EXPECT_DOUBLE_EQ(b.usd, (b.prompt_tokens * 2.0 + b.completion_tokens * 8.0) / 1e6);
  EXPECT_DOUBLE_EQ(e->usd, a.usd + b.usd);
  EXPECT_GT(e->usd, 0);

  EXPECT_DOUBLE_EQ(a.rpm_bound_s, a.calls() / 6.0 * 60);
  EXPECT_DOUBLE_EQ(b.rpm_bound_s, b.calls() / 1000.0 * 60);
  EXPECT_DOUBLE_EQ(a.concurrency_bound_s, a.latency_s / 16);
  EXPECT_DOUBLE_EQ(e->sequential_s, a.latency_s + b.latency_s);
  EXPECT_DOUBLE_EQ(e->wall_s, a.rpm_bound_s);
  EXPECT_EQ(e->wall_binding, "a's rpm limit");
  EXPECT_GE(e->wall_s, e->longest_episode_s);
  EXPECT_GT(e->longest_episode_s, 0);
  EXPECT_LE(e->longest_episode_s, e->sequential_s);

  const std::string text = FormatEstimate(*e);
  EXPECT_THAT(text, StartsWith("DRY RUN: nothing was called."));
  EXPECT_THAT(text.substr(0, text.find('\n')), HasSubstr("synthetic"));
  EXPECT_THAT(text.substr(0, text.find('\n')), HasSubstr("not evidence"));
  EXPECT_THAT(text, HasSubstr("set by a's rpm limit"));
  EXPECT_THAT(text, HasSubstr("6/60s"));
}

TEST(DryRunTest, TheLimitWindowScalesTheRateBounds) {
  v1::GatewayConfig config = TwoProfiles();
  config.mutable_profiles(0)->set_limit_window_s(1);  // 6 calls per second.
  config.mutable_profiles(1)->set_tpm(100);           // 100 tokens per minute.
  absl::StatusOr<SweepEstimate> e = EstimateSweep(Spec(), config, {});
  ASSERT_TRUE(e.ok()) << e.status();
  const ProfileEstimate& a = *Find(*e, "a");
  const ProfileEstimate& b = *Find(*e, "b");
  EXPECT_DOUBLE_EQ(a.rpm_bound_s, a.calls() / 6.0);
  EXPECT_DOUBLE_EQ(b.tpm_bound_s, b.tokens() / 100.0 * 60);
  EXPECT_DOUBLE_EQ(e->wall_s, b.tpm_bound_s);
  EXPECT_EQ(e->wall_binding, "b's tpm limit");
}

TEST(DryRunTest, GsceCallsNoEvaluatorAndSelfRefineJudgesOnTheGeneratorsProfile) {
  v1::SweepSpec spec = Spec();
  spec.clear_methods();
  spec.add_methods()->set_name("gsce");
  spec.set_evaluator_profile("b");  // A separate evaluator, which GSCE never calls.
  absl::StatusOr<SweepEstimate> gsce = EstimateSweep(spec, TwoProfiles(), {});
  ASSERT_TRUE(gsce.ok()) << gsce.status();
  ASSERT_EQ(gsce->profiles.size(), 1u);
  EXPECT_EQ(gsce->profiles[0].name, "a");
  EXPECT_EQ(gsce->profiles[0].generator_calls, 3);  // One program per task, no refinement.
  EXPECT_EQ(gsce->profiles[0].evaluator_calls + gsce->profiles[0].self_evaluator_calls, 0);

  spec.clear_methods();
  spec.add_methods()->set_name("self_refine");
  absl::StatusOr<SweepEstimate> refine = EstimateSweep(spec, TwoProfiles(), {});
  ASSERT_TRUE(refine.ok()) << refine.status();
  ASSERT_EQ(refine->profiles.size(), 1u);
  EXPECT_EQ(refine->profiles[0].name, "a");
  EXPECT_GE(refine->profiles[0].self_evaluator_calls, 3);
  EXPECT_EQ(refine->profiles[0].evaluator_calls, 0);
}

TEST(DryRunTest, ABudgetBelowTheEstimateSaysWhereTheSweepWouldStop) {
  v1::SweepSpec spec = Spec();
  absl::StatusOr<SweepEstimate> full = EstimateSweep(spec, TwoProfiles(), {});
  ASSERT_TRUE(full.ok()) << full.status();
  spec.set_budget_usd(full->usd / 4);
  absl::StatusOr<SweepEstimate> e = EstimateSweep(spec, TwoProfiles(), {});
  ASSERT_TRUE(e.ok()) << e.status();
  EXPECT_DOUBLE_EQ(e->budget_usd, full->usd / 4);
  EXPECT_THAT(FormatEstimate(*e), HasSubstr("would stop the sweep's calls around 25%"));

  spec.set_budget_usd(full->usd * 2);
  e = EstimateSweep(spec, TwoProfiles(), {});
  ASSERT_TRUE(e.ok()) << e.status();
  EXPECT_THAT(FormatEstimate(*e), HasSubstr("covers the estimate"));
}

TEST(DryRunTest, AnEarlierRunsCacheReplacesTheSyntheticFiguresAndIsLeftAsItWas) {
  const fs::path dir = FreshDir("cache");
  const std::string path = (dir / "llm-cache.sqlite").string();
  {
    absl::StatusOr<std::unique_ptr<gateway::ResponseCache>> cache =
        gateway::ResponseCache::Open(path);
    ASSERT_TRUE(cache.ok()) << cache.status();
    // Two generator replies of "a": 1000 + 3000 prompt, 100 + 300 completion, 2 s + 4 s.
    for (int i = 0; i < 2; ++i) {
      v1::CompleteResponse r;
      r.set_content("x");
      r.mutable_usage()->set_prompt_tokens(1000 + 2000 * i);
      r.mutable_usage()->set_completion_tokens(100 + 200 * i);
      r.set_latency_s(2 + 2 * i);
      gateway::CacheEntryInfo info;
      info.profile = "a";
      info.sweep_id = "an-earlier-sweep";
      info.key_material =
          absl::StrCat(R"({"format":"uavfarm-cache-key-v1","sample_key":"seed=1/rep=0/it=)", i,
                       R"(/generator"})");
      ASSERT_TRUE((*cache)->Put(absl::StrCat("key", i), info, r).ok());
    }
  }
  const auto size = fs::file_size(path);
  const auto mtime = fs::last_write_time(path);
  std::set<fs::path> before;
  for (const auto& f : fs::directory_iterator(dir)) before.insert(f.path());

  EstimateOptions options;
  options.earlier_cache_path = path;
  absl::StatusOr<SweepEstimate> e = EstimateSweep(Spec(), TwoProfiles(), options);
  ASSERT_TRUE(e.ok()) << e.status();
  const ProfileEstimate& a = *Find(*e, "a");
  EXPECT_EQ(a.cached_replies, 2);
  // Every call of "a" at the cached means; the self-evaluations have no cached role of their
  // own and take the profile's means.
  EXPECT_EQ(a.prompt_tokens, a.calls() * 2000);
  EXPECT_EQ(a.completion_tokens, a.calls() * 200);
  EXPECT_DOUBLE_EQ(a.latency_s, a.calls() * 3.0);
  EXPECT_EQ(Find(*e, "b")->cached_replies, 0);  // "b" keeps the synthetic figures.
  EXPECT_EQ(e->cached_from_this_sweep, 0);
  EXPECT_THAT(FormatEstimate(*e), HasSubstr("2 cached replies of an earlier run"));

  std::set<fs::path> after;
  for (const auto& f : fs::directory_iterator(dir)) after.insert(f.path());
  EXPECT_EQ(after, before);
  EXPECT_EQ(fs::file_size(path), size);
  EXPECT_EQ(fs::last_write_time(path), mtime);
}

TEST(DryRunTest, TheEmbeddedRunsEstimateCreatesNothingInTheRunRoot) {
  const fs::path root = FreshDir("run_root");
  EmbeddedOptions run;
  run.run_root = root.string();
  run.gateway = TwoProfiles();
  absl::StatusOr<SweepEstimate> e = EstimateEmbeddedRun(Spec(), run);
  ASSERT_TRUE(e.ok()) << e.status();
  EXPECT_EQ(e->episodes, 9);
  EXPECT_TRUE(Empty(root));

  // Without profiles the run would put every role on the synthetic LLM; so does the estimate.
  run.gateway.Clear();
  e = EstimateEmbeddedRun(Spec(), run);
  ASSERT_TRUE(e.ok()) << e.status();
  ASSERT_EQ(e->profiles.size(), 1u);
  EXPECT_EQ(e->profiles[0].name, "synthetic");
  EXPECT_TRUE(e->profiles[0].synthetic_provider);
  EXPECT_EQ(e->usd, 0);
  EXPECT_TRUE(Empty(root));
}

TEST(DryRunTest, WithoutAGatewayConfigItGivesCallsAndTokensAndSaysWhatIsMissing) {
  absl::StatusOr<SweepEstimate> e = EstimateSweep(Spec(), v1::GatewayConfig(), {});
  ASSERT_TRUE(e.ok()) << e.status();
  EXPECT_FALSE(e->prices_known);
  EXPECT_GT(e->calls, 0);
  EXPECT_EQ(e->usd, 0);
  const std::string text = FormatEstimate(*e);
  EXPECT_THAT(text, HasSubstr("--gateway_config"));
  EXPECT_THAT(text, ::testing::Not(HasSubstr("$")));
}

TEST(DryRunTest, ASpecTheRunWouldRefuseIsRefused) {
  v1::SweepSpec spec = Spec();
  spec.set_generator_profile("nope");
  absl::StatusOr<SweepEstimate> e = EstimateSweep(spec, TwoProfiles(), {});
  EXPECT_EQ(e.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(e.status().message(), HasSubstr("nope"));
}

}  // namespace
}  // namespace uavfarm::coordinator
