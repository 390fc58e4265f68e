// The coordinator's gRPC service: sweeps for users, leases for workers.
//
// It is a thin layer over the Journal: SubmitSweep validates and plans a spec and journals it
// (submitting the same spec again returns the existing sweep, which is how a re-run resumes);
// LeaseEpisodes / Heartbeat / ReportEpisode move episodes through their leases; when the last
// episode of a sweep lands, the finisher aggregates it and stores the report. Bad requests get
// INVALID_ARGUMENT or NOT_FOUND with a message naming what is wrong; a sweep past a bound
// (CoordinatorOptions) gets INVALID_ARGUMENT, or RESOURCE_EXHAUSTED for too many open sweeps,
// naming the bound and the count; nothing is written then.
#ifndef UAVFARM_COORDINATOR_SERVICE_H_
#define UAVFARM_COORDINATOR_SERVICE_H_

#include <atomic>
#include <functional>
#include <map>
#include <memory>
#include <string>

#include "absl/container/flat_hash_set.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/time.h"
#include "coordinator/journal.h"
#include "coordinator/planner.h"
#include "coordinator/report.h"
#include "coordinator/spec.h"
#include "uavfarm/v1/farm.grpc.pb.h"

namespace uavfarm::coordinator {

struct CoordinatorOptions {
  absl::Duration lease_ttl = absl::Seconds(30);             // Lifetime without a heartbeat.
  absl::Duration watch_interval = absl::Milliseconds(500);  // WatchSweep update period.
  SpecContext context;            // Names specs are checked against.
  // Bounds on what one submitter may ask for, checked before anything is planned or written:
  // a sweep's episodes (from the grid's dimensions), sweeps running at once (a re-submitted
  // sweep resumes and is not counted), and the serialised spec.
  int64_t max_episodes_per_sweep = kDefaultMaxEpisodesPerSweep;
  int max_open_sweeps = 64;             // 0 = unbounded.
  int64_t max_spec_bytes = 4 << 20;     // 0 = unbounded.
  // Called once when a sweep's last episode lands (also after a restart, for a sweep that
  // finished while no report was stored). Writes the report; its error is logged, not fatal.
  std::function<absl::Status(Journal*, const SweepRow&, const std::vector<v1::EpisodeResult>&)>
      finisher;
  // Wall clock; replaceable in tests. Only leases and progress use it.
  std::function<absl::Time()> now;
};

class CoordinatorService final : public v1::Coordinator::Service {
 public:
  CoordinatorService(Journal* journal, CoordinatorOptions options);

  grpc::Status SubmitSweep(grpc::ServerContext*, const v1::SubmitSweepRequest*,
                           v1::SubmitSweepResponse*) override;
  grpc::Status GetSweep(grpc::ServerContext*, const v1::GetSweepRequest*,
                        v1::SweepStatus*) override;
  grpc::Status WatchSweep(grpc::ServerContext*, const v1::WatchSweepRequest*,
                          grpc::ServerWriter<v1::SweepStatus>*) override;
  grpc::Status CancelSweep(grpc::ServerContext*, const v1::CancelSweepRequest*,
                           v1::CancelSweepResponse*) override;
  grpc::Status ResumeSweep(grpc::ServerContext*, const v1::ResumeSweepRequest*,
                           v1::ResumeSweepResponse*) override;
  grpc::Status LeaseEpisodes(grpc::ServerContext*, const v1::LeaseEpisodesRequest*,
                             v1::LeaseEpisodesResponse*) override;
  grpc::Status ReportEpisode(grpc::ServerContext*, const v1::ReportEpisodeRequest*,
                             v1::ReportEpisodeResponse*) override;
  grpc::Status Heartbeat(grpc::ServerContext*, const v1::HeartbeatRequest*,
                         v1::HeartbeatResponse*) override;
  grpc::Status GetReport(grpc::ServerContext*, const v1::GetReportRequest*,
                         v1::GetReportResponse*) override;

  // Runs the finisher for every sweep that is complete but has no stored report (after a
  // restart). Returns the first error.
  absl::Status FinishPending();

  // Stops WatchSweep streams (for shutdown).
  void Shutdown() {
    shutting_down_ = true;
    NoteSweepStateChanged();
  }

 private:
  // LLM usage and per-worker throughput, kept in memory and rebuilt from results on restart.
  struct Tally {
    LlmUsage usage;
    // Episodes in `usage`: the tally is rebuilt from the journal, which may already hold the
    // report being added (and any that raced it), so each episode is counted once by id.
    absl::flat_hash_set<std::string> counted;
    std::map<std::string, std::pair<int, absl::Time>> worker_done;  // worker -> (count, first)
  };

  absl::StatusOr<v1::SweepStatus> Status(const std::string& sweep_id);
  absl::Status MaybeFinish(const std::string& sweep_id);
  // MaybeFinish for every running sweep; failures are logged.
  void FinishIdleSweeps();
  void AddToTally(Tally* tally, const v1::EpisodeResult& result, absl::Time now);
  Tally* TallyFor(const std::string& sweep_id) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  // Wakes WatchSweep streams early: a sweep finished or was cancelled, or shutdown began.
  void NoteSweepStateChanged();

  Journal* journal_;
  CoordinatorOptions options_;
  std::atomic<bool> shutting_down_{false};
  absl::Mutex mu_;
  std::map<std::string, Tally> tallies_ ABSL_GUARDED_BY(mu_);
  absl::Mutex finish_mu_;  // Serialises finishers so a report is written once.
  absl::Mutex state_mu_;
  absl::CondVar state_changed_;
  int64_t state_changes_ ABSL_GUARDED_BY(state_mu_) = 0;
};

}  // namespace uavfarm::coordinator

#endif  // UAVFARM_COORDINATOR_SERVICE_H_
