// A simulation worker's pull loop: lease episodes from the coordinator, run them, report.
//
// The loop keeps many episodes in flight — as many as its InFlightWindow allows, which grows
// while the LLM gateway admits calls at once (in_flight_window.h) — each on a thread of its
// own, while CpuSlots (one per core) bound how many of them compute at a time; an episode
// waiting on the LLM gives its slot up. The loop owns no durable state: every result is
// reported (and re-sent until the coordinator acknowledges it or the lease is known lost),
// leases are kept alive by heartbeats from a second thread, and a lost lease cancels its
// episode. When the coordinator is unreachable the loop backs off exponentially (capped) and
// tries again, so a coordinator restart costs time, never results. Stop() returns promptly;
// episodes in progress are cancelled and their leases left to expire (or, with `drain`,
// finished and reported first). A refused or failing coordinator call is logged once per
// change of its status code, naming the coordinator.
#ifndef UAVFARM_SIM_WORKER_WORKER_PULL_LOOP_H_
#define UAVFARM_SIM_WORKER_WORKER_PULL_LOOP_H_

#include <atomic>
#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "absl/synchronization/mutex.h"
#include "absl/synchronization/notification.h"
#include "absl/time/time.h"
#include "sim_worker/episode/cpu_slots.h"
#include "sim_worker/episode/runner.h"
#include "sim_worker/worker/in_flight_window.h"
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
                                     v1::LeaseEpisodesResponse* response,
                                     absl::Duration timeout) = 0;
  virtual grpc::Status ReportEpisode(const v1::ReportEpisodeRequest& request,
                                     v1::ReportEpisodeResponse* response,
                                     absl::Duration timeout) = 0;
  virtual grpc::Status Heartbeat(const v1::HeartbeatRequest& request,
                                 v1::HeartbeatResponse* response, absl::Duration timeout) = 0;
};

// A link to the coordinator behind `channel`; each call's deadline is `timeout` from now.
std::shared_ptr<CoordinatorLink> CoordinatorOverRpc(std::shared_ptr<grpc::Channel> channel);

struct PullLoopOptions {
  std::string worker_id;          // Stable, unique name of this worker.
  // Heartbeat period; keep well below the lease TTL.
  absl::Duration heartbeat = absl::Seconds(2);
  absl::Duration idle_poll = absl::Milliseconds(200);  // Wait when there is no work.
  absl::Duration max_backoff = absl::Seconds(5);       // Cap of the reconnect backoff.
  absl::Duration rpc_timeout = absl::Seconds(10);      // Deadline of each coordinator RPC.
  bool exit_when_idle = false;    // Return from Run() once no sweep has work (embedded runs).
  std::string coordinator_name;   // Coordinator address, for log lines only.
  bool log_episodes = false;      // Leases and reports as info log events, not verbose ones.
  // Bound how many episodes compute at once; null = one slot per core. Share them with the
  // runner's LlmClient (it yields the slot during calls through the thread's Hold).
  std::shared_ptr<episode::CpuSlots> cpu;
  // Episodes in flight; null = a fixed window of as many as there are CPU slots.
  std::shared_ptr<InFlightWindow> window;
};

class PullLoop {
 public:
  PullLoop(std::shared_ptr<grpc::Channel> coordinator, episode::EpisodeRunner* runner,
           PullLoopOptions options);
  PullLoop(std::shared_ptr<CoordinatorLink> coordinator, episode::EpisodeRunner* runner,
           PullLoopOptions options);
  ~PullLoop();

  // Runs until Stop() (or, with exit_when_idle, until the coordinator has no work and no
  // episode of this loop is in flight). May be called again after it returned.
  void Run();
  // Asks Run() to return; with `drain` the episodes in flight are finished and reported first.
  void Stop(bool drain = false);

  int episodes_reported() const { return reported_; }
  // Most episodes that were in flight at once so far.
  int peak_in_flight();

 private:
  struct Running {
    v1::Lease lease;
    std::shared_ptr<std::atomic<bool>> cancel;
  };

  void HeartbeatLoop();
  // Runs leases handed to it, and the next one it leases itself while the window has room,
  // until Run() ends.
  void EpisodeThread();
  // Leases one episode and counts it in flight; nullopt when there is none (or no coordinator).
  std::optional<Running> LeaseOne();
  void RunEpisode(const v1::Lease& lease, std::atomic<bool>* cancel);
  bool Report(const std::string& lease_id, const v1::EpisodeResult& result);
  void Backoff(int* failures);
  // Logs `status` of `method` when its code differs from the last one logged.
  void NoteRpc(const char* method, const grpc::Status& status);
  // Hands `leases` to episode threads, starting threads where none is idle.
  void Dispatch(const v1::LeaseEpisodesResponse& leases);
  // Ends Run(): cancels (or, draining, finishes) what is in flight and joins the threads.
  void Close();

  std::shared_ptr<CoordinatorLink> coordinator_;
  episode::EpisodeRunner* runner_;
  PullLoopOptions options_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> drain_{false};
  std::atomic<int> reported_{0};
  absl::Mutex log_mu_;
  grpc::StatusCode last_logged_ ABSL_GUARDED_BY(log_mu_) = grpc::StatusCode::OK;

  absl::Mutex mu_;
  // Leased and not yet reported (or given up), by lease id.
  std::map<std::string, Running> running_ ABSL_GUARDED_BY(mu_);
  std::deque<std::string> pending_ ABSL_GUARDED_BY(mu_);  // Leased, no thread yet.
  int idle_threads_ ABSL_GUARDED_BY(mu_) = 0;
  int refilling_ ABSL_GUARDED_BY(mu_) = 0;  // Episode threads leasing their next episode.
  int64_t finished_ ABSL_GUARDED_BY(mu_) = 0;  // Episodes ended, for waits on "one ended".
  int peak_in_flight_ ABSL_GUARDED_BY(mu_) = 0;
  bool closing_ ABSL_GUARDED_BY(mu_) = false;   // Idle threads exit.
  std::vector<std::thread> threads_;            // Touched by Run()'s thread only.

  absl::Notification heartbeat_stop_;
  std::thread heartbeat_;
};

}  // namespace uavfarm::worker

#endif  // UAVFARM_SIM_WORKER_WORKER_PULL_LOOP_H_
