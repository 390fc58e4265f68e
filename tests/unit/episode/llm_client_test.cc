// LlmClient against a real gateway (gRPC on 127.0.0.1) whose admission queue is tiny: an
// overloaded gateway slows the farm's calls, it does not fail them; and the in-process path
// treats the same "busy" answer the same way.
#include "sim_worker/episode/llm_client.h"

#include <atomic>
#include <thread>
#include <vector>

#include "absl/synchronization/notification.h"
#include "gmock/gmock.h"
#include "grpcpp/create_channel.h"
#include "gtest/gtest.h"
#include "llm_gateway/server.h"

namespace uavfarm::episode {
namespace {

// Holds every call until released, counting calls that reached it.
class GateProvider : public gateway::Provider {
 public:
  GateProvider(std::shared_ptr<absl::Notification> open, std::shared_ptr<std::atomic<int>> calls)
      : open_(std::move(open)), calls_(std::move(calls)) {}
  gateway::AttemptOutcome Attempt(const gateway::ProviderCall&) override {
    ++*calls_;
    open_->WaitForNotification();
    gateway::ProviderReply reply;
    reply.content = "ok";
    reply.prompt_tokens = 10;
    reply.completion_tokens = 1;
    return gateway::AttemptOutcome::Success(reply);
  }

 private:
  std::shared_ptr<absl::Notification> open_;
  std::shared_ptr<std::atomic<int>> calls_;
};

TEST(LlmClientTest, AFullAdmissionQueueIsWaitedOutNotFailed) {
  auto open = std::make_shared<absl::Notification>();
  auto calls = std::make_shared<std::atomic<int>>(0);
  gateway::GatewayServerOptions options;
  options.http_enabled = false;
  options.gateway.config.set_cache_mode(v1::CACHE_OFF);
  v1::ModelProfile* p = options.gateway.config.add_profiles();
  p->set_name("gen");
  p->set_provider("gate");
  p->set_model("gate");
  p->set_max_concurrency(1);  // One call in flight,
  p->set_max_queued(1);       // one waiting; a third is refused as busy.
  options.gateway.providers.Register(
      "gate", [open, calls](const v1::ModelProfile&, const gateway::ProviderContext&)
                  -> absl::StatusOr<std::unique_ptr<gateway::Provider>> {
        return std::make_unique<GateProvider>(open, calls);
      });
  absl::StatusOr<std::unique_ptr<gateway::GatewayServer>> server =
      gateway::GatewayServer::Start(std::move(options));
  ASSERT_TRUE(server.ok()) << server.status();

  LlmClientOptions client_options;
  client_options.initial_backoff = absl::Seconds(0.02);
  client_options.max_backoff = absl::Seconds(0.1);
  // An outage's patience; being busy has its own.
  client_options.unavailable_retry = absl::Seconds(1);
  LlmClient client(grpc::CreateChannel((*server)->grpc_target(), grpc::InsecureChannelCredentials()),
                   client_options);
  std::atomic<bool> cancelled{false};
  std::vector<absl::StatusOr<v1::CompleteResponse>> replies(3);
  std::vector<std::thread> threads;
  for (int i = 0; i < 3; ++i) {
    threads.emplace_back([&, i] {
      v1::CompleteRequest request;
      request.set_profile("gen");
      request.set_sample_key(std::to_string(i));
      v1::ChatMessage* m = request.add_messages();
      m->set_role("user");
      m->set_content("hi");
      replies[i] = client.Complete(request, cancelled);
    });
  }
  // Until the gate opens the third call keeps being refused; it must still be trying after the
  // outage patience (1 s) has passed.
  const absl::Time give_up = absl::Now() + absl::Seconds(30);
  while (calls->load() < 1 && absl::Now() < give_up) absl::SleepFor(absl::Milliseconds(5));
  absl::SleepFor(absl::Seconds(1.5));
  open->Notify();
  for (std::thread& t : threads) t.join();
  for (const auto& reply : replies) {
    ASSERT_TRUE(reply.ok()) << reply.status();
    EXPECT_EQ(reply->content(), "ok");
  }
  EXPECT_EQ(calls->load(), 3);
}

TEST(LlmClientTest, AnInProcessBusyAnswerIsRetriedAndOtherErrorsAreNot) {
  int calls = 0;
  LlmClientOptions options;
  options.initial_backoff = absl::Seconds(0.01);
  options.max_backoff = absl::Seconds(0.02);
  LlmClient busy_twice(
      [&](const v1::CompleteRequest&, absl::Time) -> absl::StatusOr<v1::CompleteResponse> {
        if (++calls <= 2) {
          absl::Status busy = absl::ResourceExhaustedError("profile 'gen': overloaded");
          busy.SetPayload(kGatewayBusyPayload, absl::Cord("10"));
          return busy;
        }
        v1::CompleteResponse r;
        r.set_content("ok");
        return r;
      },
      options);
  std::atomic<bool> cancelled{false};
  absl::StatusOr<v1::CompleteResponse> r = busy_twice.Complete(v1::CompleteRequest(), cancelled);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(calls, 3);

  calls = 0;
  LlmClient budget(
      [&](const v1::CompleteRequest&, absl::Time) -> absl::StatusOr<v1::CompleteResponse> {
        ++calls;
        return absl::ResourceExhaustedError("budget exhausted: sweep 's' has spent $1");
      },
      options);
  EXPECT_EQ(budget.Complete(v1::CompleteRequest(), cancelled).status().code(),
            absl::StatusCode::kResourceExhausted);
  EXPECT_EQ(calls, 1);
}

}  // namespace
}  // namespace uavfarm::episode
