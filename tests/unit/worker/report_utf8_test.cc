// A report holding text that is not UTF-8 (here a provider's error message) reaches the
// coordinator parseable: before, the coordinator could not parse it, answered INTERNAL, and
// the worker retried it for as long as it lived.
#include <atomic>
#include <memory>

#include "absl/synchronization/mutex.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "sim_worker/worker/pull_loop.h"

namespace uavfarm::worker {
namespace {

// Hands out one lease, then nothing; a report is "sent over the wire" (serialized and parsed,
// as the coordinator's gRPC server does) and refused INTERNAL when it does not parse.
class WireLink final : public CoordinatorLink {
 public:
  grpc::Status LeaseEpisodes(const v1::LeaseEpisodesRequest&, v1::LeaseEpisodesResponse* response,
                             absl::Duration) override {
    absl::MutexLock lock(&mu_);
    if (!leased_) {
      leased_ = true;
      v1::Lease* lease = response->add_leases();
      lease->set_lease_id("e1-a1");
      lease->mutable_episode()->set_episode_id("e1");
      lease->mutable_episode()->set_sweep_id("s");
      lease->set_ttl_s(30);
    }
    return grpc::Status::OK;
  }
  grpc::Status ReportEpisode(const v1::ReportEpisodeRequest& request, v1::ReportEpisodeResponse*,
                             absl::Duration) override {
    v1::ReportEpisodeRequest received;
    absl::MutexLock lock(&mu_);
    if (!received.ParseFromString(request.SerializeAsString())) {
      ++unparseable_;
      if (unparseable_ >= 3 && loop_ != nullptr) loop_->Stop();  // It would go on forever.
      return grpc::Status(grpc::StatusCode::INTERNAL, "failed to parse request");
    }
    received_ = received.result();
    return grpc::Status::OK;
  }
  grpc::Status Heartbeat(const v1::HeartbeatRequest&, v1::HeartbeatResponse*,
                         absl::Duration) override {
    return grpc::Status::OK;
  }

  absl::Mutex mu_;
  bool leased_ ABSL_GUARDED_BY(mu_) = false;
  int unparseable_ ABSL_GUARDED_BY(mu_) = 0;
  v1::EpisodeResult received_ ABSL_GUARDED_BY(mu_);
  PullLoop* loop_ ABSL_GUARDED_BY(mu_) = nullptr;
};

class FailingRunner final : public episode::EpisodeRunner {
 public:
  absl::StatusOr<v1::EpisodeResult> Run(const v1::EpisodeSpec&,
                                        const std::atomic<bool>&) override {
    return absl::UnavailableError("generator call of iteration 0: provider said d\xFFown");
  }
};

TEST(ReportUtf8Test, AReportWithInvalidUtf8IsRepairedAndDeliveredOnce) {
  auto link = std::make_shared<WireLink>();
  FailingRunner runner;
  PullLoopOptions options;
  options.worker_id = "w";
  options.exit_when_idle = true;
  options.idle_poll = absl::Milliseconds(10);
  options.max_backoff = absl::Milliseconds(10);
  PullLoop loop(link, &runner, options);
  {
    absl::MutexLock lock(&link->mu_);
    link->loop_ = &loop;
  }
  loop.Run();
  absl::MutexLock lock(&link->mu_);
  EXPECT_EQ(link->unparseable_, 0);
  EXPECT_EQ(link->received_.episode_id(), "e1");
  EXPECT_EQ(link->received_.status(), v1::EPISODE_FAILED);
  EXPECT_EQ(link->received_.failure_reason(),
            "generator call of iteration 0: provider said d\xEF\xBF\xBDown");
}

}  // namespace
}  // namespace uavfarm::worker
