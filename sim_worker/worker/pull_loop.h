// A simulation worker's pull loop: lease episodes from the coordinator, run them, report.
//
// The loop owns no durable state: every result is reported (and re-sent until the coordinator
// acknowledges it or the lease is known lost), leases are kept alive by heartbeats from a
// second thread, and a lost lease cancels its episode. When the coordinator is unreachable the
// loop backs off exponentially (capped) and tries again, so a coordinator restart costs time,
// never results. Stop() returns promptly; an episode in progress is cancelled and its lease
// left to expire (or, with `drain`, finished and reported first). A refused or failing
// coordinator call is logged once per change of its status code, naming the coordinator.
#ifndef UAVFARM_SIM_WORKER_WORKER_PULL_LOOP_H_
#define UAVFARM_SIM_WORKER_WORKER_PULL_LOOP_H_

#include <atomic>
#include <memory>
#include <string>
#include <thread>

#include "absl/synchronization/mutex.h"
#include "absl/synchronization/notification.h"
#include "sim_worker/episode/runner.h"
#include "grpcpp/channel.h"
#include "uavfarm/v1/farm.grpc.pb.h"

namespace uavfarm::worker {

// The three coordinator calls a worker makes. Over RPC for a worker process; the embedded farm
// calls its coordinator's service directly instead, which saves two thread hand-offs per call.
// Both report the same grpc::Status codes, so the loop treats them alike. Thread-safe.
class CoordinatorLink {
 public:
  virtual ~CoordinatorLink() = default;
  virtual grpc::Status LeaseEpisodes(const v1::LeaseEpisodesRequest& request,
                                     v1::LeaseEpisodesResponse* response, double timeout_s) = 0;
  virtual grpc::Status ReportEpisode(const v1::ReportEpisodeRequest& request,
                                     v1::ReportEpisodeResponse* response, double timeout_s) = 0;
  virtual grpc::Status Heartbeat(const v1::HeartbeatRequest& request,
                                 v1::HeartbeatResponse* response, double timeout_s) = 0;
};

// A link to the coordinator behind `channel`; each call's deadline is `timeout_s` from now.
std::shared_ptr<CoordinatorLink> CoordinatorOverRpc(std::shared_ptr<grpc::Channel> channel);

struct PullLoopOptions {
  std::string worker_id;          // Stable, unique name of this worker.
  double heartbeat_s = 2;         // Heartbeat period; keep well below the lease TTL.
  double idle_poll_s = 0.2;       // Wait when there is no work.
  double max_backoff_s = 5;       // Cap of the reconnect backoff.
  double rpc_timeout_s = 10;      // Deadline of each coordinator RPC.
  bool exit_when_idle = false;    // Return from Run() once no sweep has work (embedded runs).
  std::string coordinator_name;   // Coordinator address, for log lines only.
  bool log_episodes = false;      // Log each lease taken and each report sent.
};

class PullLoop {
 public:
  PullLoop(std::shared_ptr<grpc::Channel> coordinator, episode::EpisodeRunner* runner,
           PullLoopOptions options);
  PullLoop(std::shared_ptr<CoordinatorLink> coordinator, episode::EpisodeRunner* runner,
           PullLoopOptions options);
  ~PullLoop();

  // Runs until Stop() (or, with exit_when_idle, until the coordinator has no work).
  void Run();
  // Asks Run() to return; with `drain` the current episode is finished and reported first.
  void Stop(bool drain = false);

  int episodes_reported() const { return reported_; }

 private:
  void HeartbeatLoop();
  bool Report(const std::string& lease_id, const v1::EpisodeResult& result);
  void Backoff(int* failures);
  // Logs `status` of `method` when its code differs from the last one logged.
  void NoteRpc(const char* method, const grpc::Status& status);

  std::shared_ptr<CoordinatorLink> coordinator_;
  episode::EpisodeRunner* runner_;
  PullLoopOptions options_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> drain_{false};
  std::atomic<int> reported_{0};
  absl::Mutex log_mu_;
  grpc::StatusCode last_logged_ ABSL_GUARDED_BY(log_mu_) = grpc::StatusCode::OK;
  absl::Mutex mu_;
  std::string current_lease_ ABSL_GUARDED_BY(mu_);
  std::shared_ptr<std::atomic<bool>> current_cancel_ ABSL_GUARDED_BY(mu_);
  absl::Notification heartbeat_stop_;
  std::thread heartbeat_;
};

}  // namespace uavfarm::worker

#endif  // UAVFARM_SIM_WORKER_WORKER_PULL_LOOP_H_
