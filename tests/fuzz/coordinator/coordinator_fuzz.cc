// libFuzzer target: an arbitrary sequence of coordinator RPCs, as a hostile or broken client or
// worker could send them, against one CoordinatorService over a real SQLite journal. The input
// drives which RPC comes next and supplies its fields: specs merged from fuzzed bytes over a
// small valid sweep (so planning and leasing are reached), worker ids, lease ids picked from
// those granted or made up, and results parsed from fuzzed bytes (any field, any string bytes).
// Any crash, sanitizer report or hang is a bug; so is a broken journal invariant: every status
// returned must be a well-formed gRPC status, the counts of a sweep must add up to its size, and
// a result the coordinator accepted must read back from the journal (the round trip) with its
// episode id.
#include <fuzzer/FuzzedDataProvider.h>
#include <stdlib.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "coordinator/journal.h"
#include "coordinator/service.h"
#include "grpcpp/server_context.h"
#include "uavfarm/v1/farm.pb.h"

namespace {

using uavfarm::coordinator::CoordinatorOptions;
using uavfarm::coordinator::CoordinatorService;
using uavfarm::coordinator::Journal;
namespace v1 = uavfarm::v1;

// One journal and service for the whole fuzzing process, in a directory of its own.
struct Farm {
  std::string dir;
  std::string suite_path;
  std::unique_ptr<Journal> journal;
  std::unique_ptr<CoordinatorService> service;
  double clock = 1000;
  std::vector<std::string> sweep_ids;
  std::vector<std::string> lease_ids;
  std::vector<std::string> episode_ids;
};

Farm& TheFarm() {
  static Farm* farm = [] {
    auto* f = new Farm;
    // In memory where the machine has it: SQLite's syncs on disk would set the pace.
    std::string templ = access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp";
    templ += "/uavfarm-coordinator-fuzz-XXXXXX";
    if (mkdtemp(templ.data()) == nullptr) __builtin_trap();
    f->dir = templ;
    std::atexit([] { std::filesystem::remove_all(TheFarm().dir); });
    // A native suite of two tasks, written by the fuzzer itself.
    f->suite_path = f->dir + "/suite.textproto";
    std::ofstream(f->suite_path)
        << "name: \"fuzz\"\n"
           "tasks { id: \"1\" text: \"Fly 5 meters north.\" ground_truth { dx: 5 } }\n"
           "tasks { id: \"2\" text: \"Turn 90 degrees clockwise.\" ground_truth { dyaw: 90 } }\n";
    absl::StatusOr<std::unique_ptr<Journal>> journal = Journal::Open(f->dir + "/journal.db");
    if (!journal.ok()) __builtin_trap();
    f->journal = std::move(*journal);
    CoordinatorOptions options;
    options.lease_ttl = absl::Seconds(5);
    options.max_episodes_per_sweep = 64;  // Keeps each input fast; bounds are checked anyway.
    options.max_open_sweeps = 8;
    options.max_spec_bytes = 1 << 16;
    options.now = [f] { return absl::UnixEpoch() + absl::Seconds(f->clock); };
    f->service = std::make_unique<CoordinatorService>(f->journal.get(), options);
    return f;
  }();
  return *farm;
}

void CheckStatus(const grpc::Status& s) {
  // A failure must say what failed.
  if (!s.ok() && s.error_message().empty()) __builtin_trap();
  if (s.error_code() < 0 || s.error_code() > 16) __builtin_trap();
}

std::string Pick(FuzzedDataProvider& in, const std::vector<std::string>& known) {
  if (!known.empty() && in.ConsumeBool()) {
    return known[in.ConsumeIntegralInRange<size_t>(0, known.size() - 1)];
  }
  return in.ConsumeRandomLengthString(64);
}

v1::SweepSpec FuzzedSpec(FuzzedDataProvider& in, const Farm& farm) {
  v1::SweepSpec spec;
  spec.set_name("fuzz");
  spec.set_seed(1);
  spec.add_suites()->set_native_path(farm.suite_path);
  spec.add_methods()->set_name("clgsce");
  spec.set_repetitions(1);
  spec.add_iteration_caps(1);
  spec.set_generator_profile("synthetic");
  spec.set_evaluator_profile("synthetic");
  v1::SweepSpec extra;
  const std::string bytes = in.ConsumeRandomLengthString(512);
  if (extra.ParseFromString(bytes)) {
    if (in.ConsumeBool()) spec.Clear();
    spec.MergeFrom(extra);
  }
  return spec;
}

void Step(FuzzedDataProvider& in, Farm& farm) {
  grpc::ServerContext context;
  CoordinatorService& service = *farm.service;
  switch (in.ConsumeIntegralInRange<int>(0, 8)) {
    case 0: {
      v1::SubmitSweepRequest request;
      *request.mutable_spec() = FuzzedSpec(in, farm);
      v1::SubmitSweepResponse response;
      const grpc::Status s = service.SubmitSweep(&context, &request, &response);
      CheckStatus(s);
      if (s.ok()) farm.sweep_ids.push_back(response.sweep_id());
      break;
    }
    case 1: {
      v1::LeaseEpisodesRequest request;
      request.set_worker_id(in.ConsumeRandomLengthString(32));
      request.set_max_episodes(in.ConsumeIntegralInRange<int>(-2, 8));
      v1::LeaseEpisodesResponse response;
      const grpc::Status s = service.LeaseEpisodes(&context, &request, &response);
      CheckStatus(s);
      for (const v1::Lease& lease : response.leases()) {
        farm.lease_ids.push_back(lease.lease_id());
        farm.episode_ids.push_back(lease.episode().episode_id());
      }
      break;
    }
    case 2: {
      v1::ReportEpisodeRequest request;
      request.set_lease_id(Pick(in, farm.lease_ids));
      v1::EpisodeResult* result = request.mutable_result();
      v1::EpisodeResult fuzzed;
      if (fuzzed.ParseFromString(in.ConsumeRandomLengthString(1024))) *result = fuzzed;
      if (in.ConsumeBool()) result->set_episode_id(Pick(in, farm.episode_ids));
      v1::ReportEpisodeResponse response;
      const grpc::Status s = service.ReportEpisode(&context, &request, &response);
      CheckStatus(s);
      if (s.ok() && response.accepted()) {
        // The round trip: what was accepted reads back.
        absl::StatusOr<std::optional<v1::EpisodeResult>> stored =
            farm.journal->Result(result->episode_id());
        if (!stored.ok() || !stored->has_value()) __builtin_trap();
        if ((*stored)->episode_id() != result->episode_id()) __builtin_trap();
      }
      break;
    }
    case 3: {
      v1::HeartbeatRequest request;
      request.set_worker_id(in.ConsumeRandomLengthString(32));
      const int n = in.ConsumeIntegralInRange<int>(0, 4);
      for (int i = 0; i < n; ++i) request.add_lease_ids(Pick(in, farm.lease_ids));
      v1::HeartbeatResponse response;
      CheckStatus(service.Heartbeat(&context, &request, &response));
      break;
    }
    case 4: {
      v1::CancelSweepRequest request;
      request.set_sweep_id(Pick(in, farm.sweep_ids));
      v1::CancelSweepResponse response;
      CheckStatus(service.CancelSweep(&context, &request, &response));
      break;
    }
    case 5: {
      v1::ResumeSweepRequest request;
      request.set_sweep_id(Pick(in, farm.sweep_ids));
      v1::ResumeSweepResponse response;
      CheckStatus(service.ResumeSweep(&context, &request, &response));
      break;
    }
    case 6: {
      v1::GetSweepRequest request;
      request.set_sweep_id(Pick(in, farm.sweep_ids));
      v1::SweepStatus response;
      const grpc::Status s = service.GetSweep(&context, &request, &response);
      CheckStatus(s);
      break;
    }
    case 7: {
      v1::GetReportRequest request;
      request.set_sweep_id(Pick(in, farm.sweep_ids));
      request.set_format(in.ConsumeRandomLengthString(8));
      v1::GetReportResponse response;
      CheckStatus(service.GetReport(&context, &request, &response));
      break;
    }
    case 8:
      // Time passes: leases expire and are handed out again.
      farm.clock += in.ConsumeFloatingPointInRange<double>(0, 20);
      break;
  }
}

// Every sweep's counts add up to its size, whatever happened to it.
void CheckSweeps(Farm& farm) {
  for (const std::string& id : farm.sweep_ids) {
    absl::StatusOr<uavfarm::coordinator::SweepCounts> counts = farm.journal->Counts(id);
    if (!counts.ok()) __builtin_trap();
    absl::StatusOr<std::vector<uavfarm::coordinator::EpisodeState>> states =
        farm.journal->EpisodeStates(id);
    if (!states.ok()) __builtin_trap();
    if (counts->total != static_cast<int>(states->size())) __builtin_trap();
    if (counts->pending + counts->running + counts->done + counts->failed + counts->cancelled !=
        counts->total) {
      __builtin_trap();
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size > 8192) return 0;
  Farm& farm = TheFarm();
  FuzzedDataProvider in(data, size);
  for (int i = 0; i < 16 && in.remaining_bytes() > 0; ++i) Step(in, farm);
  CheckSweeps(farm);
  // Keep the id lists small: a long run would otherwise make Pick() ever less likely to
  // hit a live lease.
  for (auto* ids : {&farm.lease_ids, &farm.episode_ids, &farm.sweep_ids}) {
    if (ids->size() > 256) ids->erase(ids->begin(), ids->begin() + 128);
  }
  return 0;
}
