// Provider: one backend that can answer a completion (an OpenAI-compatible HTTP endpoint, the
// replay cache, the synthetic error model, ...), and the registry that creates providers by
// the name a profile's `provider` field gives. Providers register into a registry; this
// header names none of them, so a provider depends on it and never the other way round
// (llm_gateway/default_providers.h fills a registry with the gateway's own).
//
// Contract: Attempt() makes exactly one try and classifies the result; the gateway owns
// retries, backoff, rate limits, budgets, caching and accounting around it, so a provider
// stays small. Attempt() is called concurrently from many threads. Errors never contain the
// API key (use RedactSecret on any text that came from the far side).
#ifndef UAVFARM_LLM_GATEWAY_PROVIDERS_PROVIDER_H_
#define UAVFARM_LLM_GATEWAY_PROVIDERS_PROVIDER_H_

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/time/time.h"
#include "llm_gateway/clock.h"
#include "nlohmann/json_fwd.hpp"
#include "uavfarm/v1/gateway_config.pb.h"
#include "uavfarm/v1/llm.pb.h"

namespace uavfarm::gateway {

// A successful completion as the provider reported it.
struct ProviderReply {
  std::string content;
  std::string model;  // Model name the provider reported ("" = the profile's model).
  int64_t prompt_tokens = 0;
  int64_t completion_tokens = 0;
  int64_t reasoning_tokens = 0;  // Part of completion_tokens.
  // Why the model stopped, as reported ("stop", "length", "content_filter", ...); "" = not
  // reported. "length" marks a reply cut off at the token limit.
  std::string finish_reason;
  // Latency the provider reports in place of the measured one (the synthetic provider samples
  // it without waiting); 0 = use the measured latency.
  double latency_s = 0;
  // The reply beyond the first choice's text as the provider sent it (CompleteResponse.
  // provider_json: every choice, system_fingerprint, usage with its details, ...); "" for a
  // provider that gives only text.
  std::string provider_json;
  // The provider's id for this request (its x-request-id header); "" = none.
  std::string request_id;
  // False when a streamed reply carried no usage (a server that ignores
  // stream_options.include_usage): the tokens are then unknown and the gateway charges the
  // call's reserved worst case.
  bool usage_reported = true;
};

// One chunk of a streamed reply on its way to the caller.
struct StreamChunk {
  const nlohmann::json& data;    // A chat.completion.chunk object as the provider sent it.
  const std::string& cache_key;  // The key the call's reply is cached under.
  int attempt = 1;               // The attempt that streams (1-based).
};

// Receives a streamed call's chunks as they arrive, in order, on the thread running the
// attempt. Returns false when the caller is gone: the provider aborts the transfer.
using StreamSink = std::function<bool(const StreamChunk& chunk)>;

// Why an attempt failed; drives retries, the adaptive limiter and the counters.
enum class FailureKind {
  kNone,
  kRateLimited,  // HTTP 429.
  kServerError,  // HTTP 5xx (and 408/409).
  kTimeout,      // No complete response before the attempt deadline.
  kTransport,    // Connection refused/reset/closed early.
  kMalformed,    // A 2xx whose body is not a valid completion.
  kFatal,        // Not worth retrying (400, 401/403, 404, bad config, replay miss, ...).
};

struct AttemptOutcome {
  absl::Status status;  // OK exactly when the attempt produced `reply`.
  ProviderReply reply;
  FailureKind failure = FailureKind::kNone;
  int http_status = 0;                        // 0 when no HTTP response arrived.
  std::optional<absl::Duration> retry_hint;   // Provider's "not before", from this attempt.
  // Time from the start of Attempt() until the request went out (connection set up, bytes
  // about to be written); the rate window charges the request from then. Zero = at once.
  absl::Duration send_delay = absl::ZeroDuration();
  // The request provably never left (no connection, no time left): its rate-window charge is
  // given back. Leave false when unsure; the provider may have counted it.
  bool never_sent = false;
  // Chunks of this attempt that reached the stream sink. Once one has, the caller has seen
  // part of the reply and the attempt is not retried (its failure is fatal).
  int64_t streamed_chunks = 0;
  // Requests that went out on the wire for this attempt: more than one when the transport
  // re-sent it on its own (libcurl does when a reused connection turns out dead); each is
  // charged to the rate window (unless may_resend charged it already). 0 = not counted (one,
  // or none when never_sent).
  int requests_sent = 0;

  bool ok() const { return status.ok(); }
  bool retryable() const { return !ok() && failure != FailureKind::kFatal; }

  static AttemptOutcome Success(ProviderReply reply);
  static AttemptOutcome Fatal(absl::Status status, int http_status = 0);
  static AttemptOutcome Retryable(FailureKind kind, absl::Status status, int http_status = 0,
                                  std::optional<absl::Duration> retry_hint = std::nullopt);
};

// Everything one attempt needs. References stay valid for the duration of Attempt().
struct ProviderCall {
  const v1::CompleteRequest& request;  // As the client sent it (messages, task, sample key).
  const v1::SamplingParams& params;    // Effective params (profile defaults applied).
  const v1::ModelProfile& profile;
  const std::string& cache_key;        // Hex key the response will be cached under.
  absl::Time deadline;                 // Give up on this attempt at this time.
  int attempt = 1;                     // 1-based.
  // Non-null when the caller takes the reply as a stream: a provider that can stream hands
  // each chunk to it as it arrives and still returns the whole reply; one that cannot ignores
  // it (the caller then plays the reply back as a stream).
  const StreamSink* stream = nullptr;
  // Whether the caller has gone away (disconnected, cancelled its RPC); unset = never. A
  // provider that can abort a request in flight asks it while waiting and then fails the
  // attempt with CANCELLED. Cheap to call; called on the thread running the attempt.
  std::function<bool()> cancelled;
  // Asked before the transport sends the request again on its own (a re-send after a reused
  // connection died): true = the send is charged to the rate window, go ahead; false = it
  // does not fit, fail the attempt instead (retryable). Unset = always go ahead.
  std::function<bool()> may_resend;
};

class Provider {
 public:
  virtual ~Provider() = default;
  virtual AttemptOutcome Attempt(const ProviderCall& call) = 0;
  // Metered providers go through the profile's rate limiter, budget checks and retries.
  // A provider that never reaches a model (replay) returns false.
  virtual bool Metered() const { return true; }
  // The provider answers with this process's CPU (the synthetic model computes a reply, replay
  // reads one) instead of waiting on a remote model: an in-process caller should count the
  // call as computing, not as waiting.
  virtual bool ComputesLocally() const { return false; }
  // Whether the provider can serve the profile at all, found out as cheaply as it can (no
  // completion where a listing tells): the key is readable and accepted, the endpoint
  // reachable, the model known. Called before a sweep spends anything; OK by default.
  virtual absl::Status Check(absl::Time /*deadline*/) { return absl::OkStatus(); }
  // Whether the provider forwards CompleteRequest.extra_json and ChatMessage.raw_json verbatim
  // (an OpenAI-compatible endpoint does). For one that does not, the gateway refuses a call
  // using any such field except the harmless few (request_fields.h), naming them, instead of
  // answering as if they had not been sent.
  virtual bool ForwardsRequestFields() const { return false; }
};

// What a factory gets besides the profile.
struct ProviderContext {
  std::string api_key;  // Resolved from the profile's env var or key file; may be empty.
  Clock* clock = nullptr;
};

using ProviderFactory = std::function<absl::StatusOr<std::unique_ptr<Provider>>(
    const v1::ModelProfile& profile, const ProviderContext& context)>;

class ProviderRegistry {
 public:
  // Adds or replaces the factory for `name`.
  void Register(const std::string& name, ProviderFactory factory);
  bool Has(const std::string& name) const { return factories_.count(name) > 0; }
  std::vector<std::string> Names() const;
  // INVALID_ARGUMENT naming the profile and the known providers when `profile.provider()` is
  // not registered.
  absl::StatusOr<std::unique_ptr<Provider>> Create(const v1::ModelProfile& profile,
                                                   const ProviderContext& context) const;

 private:
  std::map<std::string, ProviderFactory> factories_;
};

// `text` with every run of at least kMinRedactedRun characters that also occurs in `secret`
// replaced by "[redacted]" (overlapping or adjacent runs become one marker); a secret shorter
// than that is redacted where it occurs whole. Providers quote keys back cut or truncated, so
// the whole key is not enough. No-op for an empty secret. Cost: O((text + secret) * 8) to pack the
// 8-character windows plus a binary search among the secret's windows per text position, so a
// 1 MB body against a 200-character key takes milliseconds.
inline constexpr size_t kMinRedactedRun = 8;
std::string RedactSecret(absl::string_view text, absl::string_view secret);

}  // namespace uavfarm::gateway

#endif  // UAVFARM_LLM_GATEWAY_PROVIDERS_PROVIDER_H_
