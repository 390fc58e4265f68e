#include "sim_worker/worker/pull_loop.h"

#include <algorithm>
#include <functional>
#include <optional>
#include <random>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "base/log.h"
#include "base/proto_utf8.h"
#include "grpcpp/channel.h"

namespace uavfarm::worker {
namespace {

const char* StatusCodeName(grpc::StatusCode code) {
  switch (code) {
    case grpc::StatusCode::OK: return "OK";
    case grpc::StatusCode::CANCELLED: return "CANCELLED";
    case grpc::StatusCode::UNKNOWN: return "UNKNOWN";
    case grpc::StatusCode::INVALID_ARGUMENT: return "INVALID_ARGUMENT";
    case grpc::StatusCode::DEADLINE_EXCEEDED: return "DEADLINE_EXCEEDED";
    case grpc::StatusCode::NOT_FOUND: return "NOT_FOUND";
    case grpc::StatusCode::ALREADY_EXISTS: return "ALREADY_EXISTS";
    case grpc::StatusCode::PERMISSION_DENIED: return "PERMISSION_DENIED";
    case grpc::StatusCode::RESOURCE_EXHAUSTED: return "RESOURCE_EXHAUSTED";
    case grpc::StatusCode::FAILED_PRECONDITION: return "FAILED_PRECONDITION";
    case grpc::StatusCode::ABORTED: return "ABORTED";
    case grpc::StatusCode::OUT_OF_RANGE: return "OUT_OF_RANGE";
    case grpc::StatusCode::UNIMPLEMENTED: return "UNIMPLEMENTED";
    case grpc::StatusCode::INTERNAL: return "INTERNAL";
    case grpc::StatusCode::UNAVAILABLE: return "UNAVAILABLE";
    case grpc::StatusCode::DATA_LOSS: return "DATA_LOSS";
    case grpc::StatusCode::UNAUTHENTICATED: return "UNAUTHENTICATED";
    default: return "UNRECOGNIZED";
  }
}

void SetDeadline(grpc::ClientContext* ctx, absl::Duration timeout) {
  ctx->set_deadline(absl::ToChronoTime(absl::Now() + timeout));
}

class RpcCoordinatorLink final : public CoordinatorLink {
 public:
  explicit RpcCoordinatorLink(std::shared_ptr<grpc::Channel> channel)
      : stub_(v1::Coordinator::NewStub(std::move(channel))) {}

  grpc::Status LeaseEpisodes(const v1::LeaseEpisodesRequest& request,
                             v1::LeaseEpisodesResponse* response, absl::Duration timeout) override {
    grpc::ClientContext ctx;
    SetDeadline(&ctx, timeout);
    return stub_->LeaseEpisodes(&ctx, request, response);
  }
  grpc::Status ReportEpisode(const v1::ReportEpisodeRequest& request,
                             v1::ReportEpisodeResponse* response, absl::Duration timeout) override {
    grpc::ClientContext ctx;
    SetDeadline(&ctx, timeout);
    return stub_->ReportEpisode(&ctx, request, response);
  }
  grpc::Status Heartbeat(const v1::HeartbeatRequest& request, v1::HeartbeatResponse* response,
                         absl::Duration timeout) override {
    grpc::ClientContext ctx;
    SetDeadline(&ctx, timeout);
    return stub_->Heartbeat(&ctx, request, response);
  }

 private:
  std::unique_ptr<v1::Coordinator::Stub> stub_;
};

}  // namespace

std::shared_ptr<CoordinatorLink> CoordinatorOverRpc(std::shared_ptr<grpc::Channel> channel) {
  return std::make_shared<RpcCoordinatorLink>(std::move(channel));
}

PullLoop::PullLoop(std::shared_ptr<grpc::Channel> coordinator, episode::EpisodeRunner* runner,
                   PullLoopOptions options)
    : PullLoop(CoordinatorOverRpc(std::move(coordinator)), runner, std::move(options)) {}

PullLoop::PullLoop(std::shared_ptr<CoordinatorLink> coordinator, episode::EpisodeRunner* runner,
                   PullLoopOptions options)
    : coordinator_(std::move(coordinator)), runner_(runner), options_(std::move(options)) {
  if (!options_.cpu) options_.cpu = std::make_shared<episode::CpuSlots>(0);
  if (!options_.window) {
    options_.window =
        std::make_shared<InFlightWindow>(options_.cpu->slots(), options_.cpu->slots());
  }
  heartbeat_ = std::thread([this] { HeartbeatLoop(); });
}

PullLoop::~PullLoop() {
  Stop();
  heartbeat_stop_.Notify();
  heartbeat_.join();
}

void PullLoop::Stop(bool drain) {
  drain_ = drain;
  stop_ = true;
  absl::MutexLock lock(&mu_);  // Also wakes Run()'s waits, which read stop_.
  if (!drain) {
    for (auto& [id, running] : running_) *running.cancel = true;
  }
}

int PullLoop::peak_in_flight() {
  absl::MutexLock lock(&mu_);
  return peak_in_flight_;
}

void PullLoop::Backoff(int* failures) {
  // Exponential with jitter; the jitter only spreads reconnects, it never touches a result.
  static thread_local std::minstd_rand jitter(
      static_cast<uint32_t>(std::hash<std::string>()(options_.worker_id)));
  const absl::Duration base =
      std::min(options_.max_backoff, absl::Milliseconds(100) * (1 << std::min(*failures, 10)));
  const absl::Duration wait =
      base * (0.5 + 0.5 * std::uniform_real_distribution<double>()(jitter));
  ++*failures;
  const absl::Duration step = absl::Milliseconds(50);
  for (absl::Duration slept; slept < wait && !stop_; slept += step) absl::SleepFor(step);
}

void PullLoop::NoteRpc(const char* method, const grpc::Status& status) {
  absl::MutexLock lock(&log_mu_);
  if (status.error_code() == last_logged_) return;
  last_logged_ = status.error_code();
  const char* target =
      options_.coordinator_name.empty() ? "coordinator" : options_.coordinator_name.c_str();
  if (status.ok()) {
    base::LogInfo("worker", absl::StrCat("coordinator ", target, " reachable again"),
                  {{"worker", options_.worker_id}});
    return;
  }
  const char* hint = "";
  if (status.error_code() == grpc::StatusCode::UNAUTHENTICATED) {
    hint = " (check the bearer token: --auth_token_file)";
  } else if (status.error_code() == grpc::StatusCode::UNAVAILABLE) {
    hint = " (unreachable, or a TLS mismatch: --tls, --tls_ca); retrying with backoff";
  }
  base::LogWarning("worker",
                   absl::StrCat("coordinator ", target, " refused ", method, ": ",
                                StatusCodeName(status.error_code()), ": ",
                                status.error_message(), hint),
                   {{"worker", options_.worker_id}});
}

void PullLoop::HeartbeatLoop() {
  // A heartbeat names every lease held; long lists go in parts so no message grows unbounded.
  constexpr int kLeasesPerHeartbeat = 256;
  while (!heartbeat_stop_.WaitForNotificationWithTimeout(options_.heartbeat)) {
    std::vector<std::pair<std::string, std::shared_ptr<std::atomic<bool>>>> leases;
    {
      absl::MutexLock lock(&mu_);
      for (const auto& [id, running] : running_) leases.emplace_back(id, running.cancel);
    }
    for (size_t first = 0; first < leases.size(); first += kLeasesPerHeartbeat) {
      v1::HeartbeatRequest req;
      req.set_worker_id(options_.worker_id);
      const size_t end = std::min(leases.size(), first + kLeasesPerHeartbeat);
      for (size_t i = first; i < end; ++i) req.add_lease_ids(leases[i].first);
      v1::HeartbeatResponse resp;
      grpc::Status status = coordinator_->Heartbeat(req, &resp, options_.rpc_timeout);
      NoteRpc("Heartbeat", status);
      if (!status.ok()) break;  // Retried next period.
      for (const std::string& lost : resp.expired_lease_ids()) {
        for (size_t i = first; i < end; ++i) {
          if (leases[i].first == lost) *leases[i].second = true;
        }
      }
    }
  }
}

bool PullLoop::Report(const std::string& lease_id, const v1::EpisodeResult& result) {
  int failures = 0;
  while (true) {
    v1::ReportEpisodeRequest req;
    req.set_lease_id(lease_id);
    *req.mutable_result() = result;
    v1::ReportEpisodeResponse resp;
    grpc::Status s = coordinator_->ReportEpisode(req, &resp, options_.rpc_timeout);
    NoteRpc("ReportEpisode", s);
    if (s.ok()) {
      base::Log(options_.log_episodes ? base::LogLevel::kInfo : base::LogLevel::kVerbose,
                "worker", "episode reported",
                {{"worker", options_.worker_id},
                 {"sweep", result.sweep_id()},
                 {"episode", result.episode_id()},
                 {"status", result.status() == v1::EPISODE_DONE ? "done" : "failed"},
                 {"outcome", resp.accepted() ? "accepted" : "duplicate"},
                 {"reason", result.failure_reason()}});
      return true;
    }
    if (s.error_code() == grpc::StatusCode::INVALID_ARGUMENT ||
        s.error_code() == grpc::StatusCode::NOT_FOUND) {
      base::LogError("worker", "report rejected",
                     {{"worker", options_.worker_id},
                      {"sweep", result.sweep_id()},
                      {"episode", result.episode_id()},
                      {"error", s.error_message()}});
      return false;
    }
    // Coordinator unreachable: keep the result and try again; it is never dropped while the
    // worker lives (a non-draining Stop gives up, the lease then expires and is redone).
    if (stop_ && !drain_) return false;
    Backoff(&failures);
  }
}

void PullLoop::RunEpisode(const v1::Lease& lease, std::atomic<bool>* cancel) {
  base::Log(options_.log_episodes ? base::LogLevel::kInfo : base::LogLevel::kVerbose, "worker",
            "episode leased",
            {{"worker", options_.worker_id},
             {"sweep", lease.episode().sweep_id()},
             {"episode", lease.episode().episode_id()},
             {"lease", lease.lease_id()}});
  absl::StatusOr<v1::EpisodeResult> result = absl::CancelledError("episode cancelled");
  {
    episode::CpuSlots::Hold computing(options_.cpu.get());
    if (!*cancel) result = runner_->Run(lease.episode(), *cancel);
  }
  v1::EpisodeResult report;
  if (result.ok()) {
    report = *std::move(result);
    report.set_status(v1::EPISODE_DONE);
  } else {
    report.set_status(v1::EPISODE_FAILED);
    report.set_failure_reason(std::string(result.status().message()));
  }
  report.set_episode_id(lease.episode().episode_id());
  report.set_sweep_id(lease.episode().sweep_id());
  report.set_worker_id(options_.worker_id);
  // A string that is not UTF-8 (a provider's error text, say) would make the report unparseable
  // on the coordinator, which then answers INTERNAL to every retry of it.
  if (const std::vector<std::string> fields = base::MakeValidUtf8Fields(&report); !fields.empty()) {
    base::LogWarning("worker", "invalid UTF-8 in the result replaced with U+FFFD",
                     {{"worker", options_.worker_id},
                      {"sweep", report.sweep_id()},
                      {"episode", report.episode_id()},
                      {"fields", absl::StrJoin(fields, ",")}});
  }
  // A cancelled run stopped early: its result is partial, so the lease is left to expire and
  // the episode is redone elsewhere.
  if (!*cancel && Report(lease.lease_id(), report)) ++reported_;
}

void PullLoop::EpisodeThread() {
  std::optional<Running> next;
  while (true) {
    if (!next) {
      absl::MutexLock lock(&mu_);
      ++idle_threads_;
      mu_.Await(absl::Condition(
          +[](PullLoop* l) ABSL_EXCLUSIVE_LOCKS_REQUIRED(l->mu_) {
            return !l->pending_.empty() || l->closing_;
          },
          this));
      --idle_threads_;
      if (pending_.empty()) return;
      next = running_.at(pending_.front());
      pending_.pop_front();
    }
    const Running running = *std::move(next);
    next.reset();
    RunEpisode(running.lease, running.cancel.get());
    bool refill = false;
    {
      absl::MutexLock lock(&mu_);
      running_.erase(running.lease.lease_id());
      ++finished_;
      // The thread that finished leases the next episode itself: a hand-off to Run()'s thread
      // and back costs two wake-ups per episode, a tenth of each CPU on a VM (measured).
      refill = !stop_ && !closing_ &&
               static_cast<int>(running_.size()) + refilling_ < options_.window->target();
      if (refill) ++refilling_;
    }
    if (refill) next = LeaseOne();
  }
}

std::optional<PullLoop::Running> PullLoop::LeaseOne() {
  v1::LeaseEpisodesRequest req;
  req.set_worker_id(options_.worker_id);
  req.set_max_episodes(1);
  v1::LeaseEpisodesResponse resp;
  const grpc::Status s = coordinator_->LeaseEpisodes(req, &resp, options_.rpc_timeout);
  NoteRpc("LeaseEpisodes", s);
  absl::MutexLock lock(&mu_);
  --refilling_;
  // No work, or no coordinator: Run() polls and backs off. A lease that arrives after a
  // non-draining Stop() is let go (it expires and is redone elsewhere).
  if (!s.ok() || resp.leases().empty() || (stop_ && !drain_)) return std::nullopt;
  const v1::Lease& lease = resp.leases(0);
  Running running{lease, std::make_shared<std::atomic<bool>>(false)};
  running_[lease.lease_id()] = running;
  peak_in_flight_ = std::max(peak_in_flight_, static_cast<int>(running_.size()));
  return running;
}

void PullLoop::Dispatch(const v1::LeaseEpisodesResponse& leases) {
  int start = 0;
  {
    absl::MutexLock lock(&mu_);
    for (const v1::Lease& lease : leases.leases()) {
      running_[lease.lease_id()] = Running{lease, std::make_shared<std::atomic<bool>>(false)};
      pending_.push_back(lease.lease_id());
    }
    peak_in_flight_ = std::max(peak_in_flight_, static_cast<int>(running_.size()));
    start = std::max(0, static_cast<int>(pending_.size()) - idle_threads_);
  }
  for (int i = 0; i < start; ++i) threads_.emplace_back([this] { EpisodeThread(); });
}

void PullLoop::Close() {
  {
    absl::MutexLock lock(&mu_);
    closing_ = true;
    if (!drain_) {
      // Leases not started yet are simply let go: they expire and are redone elsewhere.
      for (const std::string& id : pending_) running_.erase(id);
      pending_.clear();
      for (auto& [id, running] : running_) *running.cancel = true;
    }
  }
  for (std::thread& t : threads_) t.join();
  threads_.clear();
  absl::MutexLock lock(&mu_);
  closing_ = false;
  running_.clear();
}

void PullLoop::Run() {
  int failures = 0;
  while (!stop_) {
    int room = 0;
    {
      // Lease when the window has room; the window grows without telling, so look again now
      // and then.
      absl::MutexLock lock(&mu_);
      auto has_room = [this]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) {
        return stop_ ||
               static_cast<int>(running_.size()) + refilling_ < options_.window->target();
      };
      while (!has_room()) {
        mu_.AwaitWithTimeout(absl::Condition(&has_room), absl::Milliseconds(50));
      }
      room = options_.window->target() - static_cast<int>(running_.size()) - refilling_;
    }
    if (stop_) break;
    v1::LeaseEpisodesRequest req;
    req.set_worker_id(options_.worker_id);
    req.set_max_episodes(std::clamp(room, 1, 64));
    v1::LeaseEpisodesResponse resp;
    grpc::Status s = coordinator_->LeaseEpisodes(req, &resp, options_.rpc_timeout);
    NoteRpc("LeaseEpisodes", s);
    if (!s.ok()) {
      Backoff(&failures);
      continue;
    }
    failures = 0;
    if (!resp.leases().empty()) {
      Dispatch(resp);
      continue;
    }
    // No work now: wait a poll period, or less when one of ours ends (a failed attempt may be
    // handed out again, and an idle loop that runs nothing may be done).
    absl::MutexLock lock(&mu_);
    if (options_.exit_when_idle && running_.empty() && refilling_ == 0) break;
    const int64_t seen = finished_;
    auto changed = [this, seen]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) {
      return stop_ || finished_ != seen;
    };
    mu_.AwaitWithTimeout(absl::Condition(&changed), options_.idle_poll);
  }
  Close();
}

}  // namespace uavfarm::worker
