#include "sim_worker/episode/llm_client.h"

#include <algorithm>
#include <chrono>
#include <thread>

#include "absl/status/status.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "base/rpc/status.h"
#include "grpcpp/client_context.h"
#include "grpcpp/create_channel.h"
#include "grpcpp/security/credentials.h"
#include "grpcpp/support/channel_arguments.h"
#include "sim_worker/episode/cpu_slots.h"

namespace uavfarm::episode {
namespace {

// The gateway's marks on a failed RPC (its wire contract, llm_gateway/server.h): "false" on an
// answer it gave after retrying the provider itself, final here too; and when to come back.
constexpr char kShouldRetryMetadata[] = "x-should-retry";
constexpr char kRetryAfterMsMetadata[] = "retry-after-ms";

std::optional<absl::Duration> Milliseconds(absl::string_view text) {
  int64_t ms = 0;
  if (!absl::SimpleAtoi(text, &ms) || ms < 0) return std::nullopt;
  return absl::Milliseconds(ms);
}

bool GatewayUnreachable(absl::StatusCode code) {
  return code == absl::StatusCode::kUnavailable || code == absl::StatusCode::kDeadlineExceeded;
}

// Sleeps up to `seconds`, waking early when `cancelled` turns true.
void SleepUnlessCancelled(absl::Duration wait, const std::atomic<bool>& cancelled) {
  const absl::Time until = absl::Now() + wait;
  while (!cancelled.load() && absl::Now() < until) {
    absl::SleepFor(std::min(absl::Milliseconds(50), until - absl::Now()));
  }
}

}  // namespace

LlmClient::LlmClient(std::shared_ptr<grpc::Channel> gateway, LlmClientOptions options)
    : stub_(v1::LlmGateway::NewStub(std::move(gateway))), options_(std::move(options)) {}

LlmClient::LlmClient(InProcessGateway gateway, LlmClientOptions options)
    : in_process_(std::move(gateway)), options_(std::move(options)) {}

absl::StatusOr<v1::CompleteResponse> LlmClient::CallOnce(const v1::CompleteRequest& request,
                                                         Failure* failure) const {
  *failure = Failure();
  if (in_process_) {
    // A gateway in this process is always reached: whatever it answers, it answered.
    absl::StatusOr<v1::CompleteResponse> response =
        in_process_(request, absl::Now() + options_.rpc_timeout);
    if (!response.ok()) {
      if (auto busy = response.status().GetPayload(kGatewayBusyPayload)) {
        failure->busy_retry_after = Milliseconds(std::string(*busy));
        if (!failure->busy_retry_after) failure->busy_retry_after = absl::ZeroDuration();
      } else {
        failure->final = true;
      }
    }
    return response;
  }
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() +
                       std::chrono::milliseconds(absl::ToInt64Milliseconds(options_.rpc_timeout)));
  if (!options_.bearer_token.empty()) {
    context.AddMetadata("authorization", absl::StrCat("Bearer ", options_.bearer_token));
  }
  v1::CompleteResponse response;
  const grpc::Status status = stub_->Complete(&context, request, &response);
  if (status.ok()) return response;
  const auto& trailers = context.GetServerTrailingMetadata();
  const auto mark = trailers.find(kShouldRetryMetadata);
  failure->final = mark != trailers.end() && mark->second == "false";
  if (!failure->final && status.error_code() == grpc::StatusCode::RESOURCE_EXHAUSTED) {
    const auto after = trailers.find(kRetryAfterMsMetadata);
    if (after != trailers.end()) {
      failure->busy_retry_after =
          Milliseconds(absl::string_view(after->second.data(), after->second.size()));
    }
  }
  return rpc::FromGrpcStatus(status);
}

absl::StatusOr<v1::CompleteResponse> LlmClient::Complete(
    const v1::CompleteRequest& request, const std::atomic<bool>& cancelled) const {
  absl::Time first_failure = absl::InfinitePast();
  absl::Time first_busy = absl::InfinitePast();
  absl::Duration backoff = options_.initial_backoff;
  for (int attempt = 1;; ++attempt) {
    if (cancelled.load()) return absl::CancelledError("episode cancelled");
    absl::StatusOr<v1::CompleteResponse> response;
    Failure failure;
    const bool waits = !(options_.computes_locally && options_.computes_locally(request));
    if (waits) {
      CpuSlots::Yield waiting_on_the_llm;
      response = CallOnce(request, &failure);
    } else {
      response = CallOnce(request, &failure);
    }
    if (response.ok()) {
      if (waits && options_.on_response) options_.on_response(request, *response);
      return response;
    }
    const absl::Status& status = response.status();
    if (failure.busy_retry_after) {
      // Busy: not an outage, so it has its own, longer patience — the call's own deadline.
      const absl::Time now = absl::Now();
      if (first_busy == absl::InfinitePast()) first_busy = now;
      const absl::Duration waited = now - first_busy;
      if (waited >= options_.rpc_timeout) {
        return absl::Status(status.code(), absl::StrCat("gateway busy for ",
                                                        absl::ToInt64Seconds(waited),
                                                        " s after ", attempt, " tries: ",
                                                        status.message()));
      }
      const absl::Duration wait =
          std::clamp(*failure.busy_retry_after, backoff, options_.max_backoff);
      SleepUnlessCancelled(wait, cancelled);
      backoff = std::min(backoff * 2, options_.max_backoff);
      continue;
    }
    if (failure.final || !GatewayUnreachable(status.code())) {
      return absl::Status(status.code(), absl::StrCat("gateway: ", status.message()));
    }
    const absl::Time now = absl::Now();
    if (first_failure == absl::InfinitePast()) first_failure = now;
    const absl::Duration waited = now - first_failure;
    if (waited >= options_.unavailable_retry) {
      return absl::Status(status.code(), absl::StrCat("gateway unreachable for ",
                                                      absl::ToInt64Seconds(waited), " s after ",
                                                      attempt, " tries: ", status.message()));
    }
    SleepUnlessCancelled(std::min(backoff, options_.unavailable_retry - waited), cancelled);
    backoff = std::min(backoff * 2, options_.max_backoff);
  }
}

std::shared_ptr<grpc::Channel> MakeGatewayChannel(const std::string& target) {
  grpc::ChannelArguments args;
  args.SetInt(GRPC_ARG_INITIAL_RECONNECT_BACKOFF_MS, 250);
  args.SetInt(GRPC_ARG_MIN_RECONNECT_BACKOFF_MS, 250);
  args.SetInt(GRPC_ARG_MAX_RECONNECT_BACKOFF_MS, 2000);
  return grpc::CreateCustomChannel(target, grpc::InsecureChannelCredentials(), args);
}

}  // namespace uavfarm::episode
