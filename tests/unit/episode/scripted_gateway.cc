#include "tests/unit/episode/scripted_gateway.h"

#include <unistd.h>

#include <map>

#include "grpcpp/create_channel.h"
#include "grpcpp/security/credentials.h"
#include "llm_gateway/providers/provider.h"

namespace uavfarm::episode::testing {
namespace {

class ScriptedProvider : public gateway::Provider {
 public:
  ScriptedProvider(ReplyFn replies, std::shared_ptr<ScriptLog> log,
                   std::shared_ptr<FinishFn> finish,
                   std::shared_ptr<std::map<std::string, int>> counts,
                   std::shared_ptr<absl::Mutex> mu)
      : replies_(std::move(replies)), log_(std::move(log)), finish_(std::move(finish)),
        counts_(std::move(counts)), mu_(std::move(mu)) {}

  gateway::AttemptOutcome Attempt(const gateway::ProviderCall& call) override {
    int index;
    {
      absl::MutexLock lock(mu_.get());
      index = (*counts_)[call.request.task().role()]++;
    }
    FinishFn finish;
    {
      absl::MutexLock lock(&log_->mu);
      log_->requests.push_back(call.request);
      finish = *finish_;
    }
    gateway::ProviderReply reply;
    reply.content = replies_(call.request, index);
    if (reply.content == kProviderError) {
      return gateway::AttemptOutcome::Retryable(
          gateway::FailureKind::kServerError,
          absl::UnavailableError("scripted provider error (HTTP 500)"), 500);
    }
    reply.finish_reason = finish ? finish(call.request, index) : "stop";
    reply.model = "scripted";
    reply.prompt_tokens = 100;
    reply.completion_tokens = 10;
    return gateway::AttemptOutcome::Success(std::move(reply));
  }

 private:
  ReplyFn replies_;
  std::shared_ptr<ScriptLog> log_;
  std::shared_ptr<FinishFn> finish_;
  std::shared_ptr<std::map<std::string, int>> counts_;
  std::shared_ptr<absl::Mutex> mu_;
};

}  // namespace

ScriptedGateway::ScriptedGateway(ReplyFn replies, std::string grpc_address, double budget_usd)
    : log_(std::make_shared<ScriptLog>()), finish_(std::make_shared<FinishFn>()) {
  gateway::GatewayServerOptions options;
  options.grpc_address = std::move(grpc_address);
  options.http_enabled = false;
  options.gateway.config.set_cache_mode(v1::CACHE_OFF);
  options.gateway.config.set_default_sweep_budget_usd(budget_usd);
  for (const char* name : {"gen", "eval"}) {
    v1::ModelProfile* p = options.gateway.config.add_profiles();
    p->set_name(name);
    p->set_provider("scripted");
    p->set_model("scripted-model");
    p->set_usd_per_mtok_input(1.0);
    p->set_usd_per_mtok_output(10.0);
    p->set_max_retries(2);
    p->set_backoff_initial_s(0.005);
    p->set_backoff_max_s(0.01);
  }
  auto counts = std::make_shared<std::map<std::string, int>>();
  auto mu = std::make_shared<absl::Mutex>();
  std::shared_ptr<ScriptLog> log = log_;
  std::shared_ptr<FinishFn> finish = finish_;
  options.gateway.providers.Register(
      "scripted", [replies, log, finish, counts, mu](const v1::ModelProfile&,
                                                     const gateway::ProviderContext&)
                      -> absl::StatusOr<std::unique_ptr<gateway::Provider>> {
        return std::make_unique<ScriptedProvider>(replies, log, finish, counts, mu);
      });
  absl::StatusOr<std::unique_ptr<gateway::GatewayServer>> server =
      gateway::GatewayServer::Start(std::move(options));
  if (server.ok()) server_ = *std::move(server);
}

ScriptedGateway::~ScriptedGateway() { Stop(); }

void ScriptedGateway::SetFinishReasons(FinishFn finish) {
  absl::MutexLock lock(&log_->mu);
  *finish_ = std::move(finish);
}

void ScriptedGateway::Stop() {
  if (server_) server_->Stop();
}

std::shared_ptr<grpc::Channel> ScriptedGateway::Channel() const {
  return grpc::CreateChannel(target(), grpc::InsecureChannelCredentials());
}

std::string Fenced(const std::string& code) {
  return "Here is the script.\n```python\n" + code + "\n```\n";
}

}  // namespace uavfarm::episode::testing
