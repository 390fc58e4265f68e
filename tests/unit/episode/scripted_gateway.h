// A real gateway (gRPC on 127.0.0.1, port 0) whose profiles "gen" and "eval" are answered by a
// scripted provider: a test-supplied function of the request, so each call's reply is fixed by
// the test. Every request the provider saw is kept for assertions. The gateway retries a failed
// attempt twice, after a few milliseconds.
#ifndef UAVFARM_TESTS_UNIT_EPISODE_SCRIPTED_GATEWAY_H_
#define UAVFARM_TESTS_UNIT_EPISODE_SCRIPTED_GATEWAY_H_

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "absl/synchronization/mutex.h"
#include "grpcpp/channel.h"
#include "llm_gateway/server.h"
#include "uavfarm/v1/llm.pb.h"

namespace uavfarm::episode::testing {

// A reply text that makes the scripted provider fail the attempt as an HTTP 500 would (a
// retryable server error), for tests of who retries a failing provider.
inline constexpr char kProviderError[] = "<scripted provider error: HTTP 500>";

// Reply text for one request; `index` counts the calls of the request's role (0-based).
using ReplyFn = std::function<std::string(const v1::CompleteRequest& request, int index)>;
// The finish reason of the same reply (e.g. "length" for one cut off at the token limit).
using FinishFn = ReplyFn;

struct ScriptLog {
  absl::Mutex mu;
  std::vector<v1::CompleteRequest> requests ABSL_GUARDED_BY(mu);
  std::vector<v1::CompleteRequest> Requests() {
    absl::MutexLock lock(&mu);
    return requests;
  }
  std::vector<v1::CompleteRequest> OfRole(const std::string& role) {
    std::vector<v1::CompleteRequest> out;
    for (auto& r : Requests()) {
      if (r.task().role() == role) out.push_back(r);
    }
    return out;
  }
};

class ScriptedGateway {
 public:
  // `grpc_address` "127.0.0.1:0" picks a free port.
  // `budget_usd` > 0 caps every sweep's spend (the gateway refuses calls beyond it).
  explicit ScriptedGateway(ReplyFn replies, std::string grpc_address = "127.0.0.1:0",
                           double budget_usd = 0);
  ~ScriptedGateway();

  bool ok() const { return server_ != nullptr; }
  // Replies finish with `finish(request, index)` from now on; by default every reply "stop"s.
  void SetFinishReasons(FinishFn finish);
  std::string target() const { return server_->grpc_target(); }
  std::shared_ptr<grpc::Channel> Channel() const;
  // The gateway itself, for runners that call it in-process.
  gateway::Gateway& Core() { return server_->gateway(); }
  ScriptLog& log() { return *log_; }
  void Stop();

 private:
  std::shared_ptr<ScriptLog> log_;
  std::shared_ptr<FinishFn> finish_;  // Guarded by log_->mu.
  std::unique_ptr<gateway::GatewayServer> server_;
};

// A reply with the script in a fenced block, as an LLM writes it.
std::string Fenced(const std::string& code);

}  // namespace uavfarm::episode::testing

#endif  // UAVFARM_TESTS_UNIT_EPISODE_SCRIPTED_GATEWAY_H_
