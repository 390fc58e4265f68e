// The episode runner's connection to the LLM gateway: one Complete call with the patience an
// episode needs.
//
// A gateway that cannot be reached (UNAVAILABLE, or an RPC that timed out, without the
// gateway's `x-should-retry: false` mark) is retried with capped exponential backoff until
// `unavailable_retry` has passed since the first failure, so a gateway restart or a short
// outage costs time, never an episode. An error the gateway itself answered — also UNAVAILABLE
// after it retried a failing provider, which a second layer of retries would only multiply —
// and any other error are returned at once with the gRPC code mapped to the absl code
// (RESOURCE_EXHAUSTED for an exhausted budget, FAILED_PRECONDITION for a replay miss, NOT_FOUND
// for an unknown profile, ...). An in-process gateway is always reached, so its errors are
// returned at once. One answer is not final: a gateway whose admission queue is full says
// "busy, come back in D" (RESOURCE_EXHAUSTED without the final mark, with `retry-after-ms`;
// in-process: kGatewayBusyPayload), and the call waits that long (at least the backoff, at most
// max_backoff) and tries again, for up to rpc_timeout — an overloaded gateway slows the
// episodes, it does not fail them.
// CANCELLED is returned as soon as `cancelled` turns true, also during a backoff wait.
// While a call is out, the calling thread's CPU slot (cpu_slots.h) is given back, so a thread
// waiting on the LLM does not keep another episode off a core (unless the call computes on
// this CPU, `computes_locally`).
// Thread-safe; one client may serve many episodes at once.
#ifndef UAVFARM_SIM_WORKER_EPISODE_LLM_CLIENT_H_
#define UAVFARM_SIM_WORKER_EPISODE_LLM_CLIENT_H_

#include <atomic>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "grpcpp/channel.h"
#include "uavfarm/v1/llm.grpc.pb.h"

namespace uavfarm::episode {

// The payload an in-process gateway sets on a status that means "busy, retry after the payload's
// milliseconds" (the gRPC front's RESOURCE_EXHAUSTED with retry-after-ms and no final mark).
inline constexpr char kGatewayBusyPayload[] = "type.uavfarm.dev/llm_client.busy_retry_after_ms";

struct LlmClientOptions {
  // Keep retrying an unreachable gateway this long.
  absl::Duration unavailable_retry = absl::Seconds(60);
  absl::Duration initial_backoff = absl::Milliseconds(250);  // First wait after a failure.
  absl::Duration max_backoff = absl::Seconds(5);             // Largest wait between tries.
  // Deadline of one Complete RPC (the gateway's own queueing and retries happen inside it).
  absl::Duration rpc_timeout = absl::Seconds(900);
  std::string bearer_token;         // Sent as "authorization: Bearer ..." when non-empty.
  // Called after every successful call that waited off this CPU (the worker sizes its episodes
  // in flight by the gateway's queueing, CompleteResponse.queued_s; a call that computed here
  // says nothing about it). Must be thread-safe and quick.
  std::function<void(const v1::CompleteRequest&, const v1::CompleteResponse&)> on_response;
  // Whether a call is answered on this thread's CPU (an in-process synthetic model): such a
  // call keeps the thread's CPU slot, since it computes rather than waits. Unset = never.
  std::function<bool(const v1::CompleteRequest&)> computes_locally;
};

// A gateway in this very process, called without RPC: the request, and the deadline an RPC
// would carry (now + rpc_timeout).
using InProcessGateway = std::function<absl::StatusOr<v1::CompleteResponse>(
    const v1::CompleteRequest& request, absl::Time deadline)>;

class LlmClient {
 public:
  LlmClient(std::shared_ptr<grpc::Channel> gateway, LlmClientOptions options);
  // Calls `gateway` directly; its errors are the gateway's answers, returned at once.
  LlmClient(InProcessGateway gateway, LlmClientOptions options);

  absl::StatusOr<v1::CompleteResponse> Complete(const v1::CompleteRequest& request,
                                                const std::atomic<bool>& cancelled) const;

  const LlmClientOptions& options() const { return options_; }

 private:
  // How the gateway answered a failed call.
  struct Failure {
    bool final = false;  // The gateway's own answer: not retried.
    std::optional<absl::Duration> busy_retry_after;  // "Busy, come back then": retried.
  };
  // One call, over RPC or in-process, with the gRPC code as the absl code.
  absl::StatusOr<v1::CompleteResponse> CallOnce(const v1::CompleteRequest& request,
                                                Failure* failure) const;

  std::unique_ptr<v1::LlmGateway::Stub> stub_;  // Null when in_process_ is set.
  InProcessGateway in_process_;
  LlmClientOptions options_;
};

// A channel to the gateway at `target` ("host:port") whose reconnect backoff is capped at 2 s
// (gRPC's default grows to 120 s), so that after an outage the runner's retries reach the
// gateway within seconds of its return instead of waiting out a long connection backoff.
std::shared_ptr<grpc::Channel> MakeGatewayChannel(const std::string& target);

}  // namespace uavfarm::episode

#endif  // UAVFARM_SIM_WORKER_EPISODE_LLM_CLIENT_H_
