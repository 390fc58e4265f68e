// Gateway: the service logic behind both fronts (gRPC and OpenAI-compatible HTTP) — request
// validation, cache lookup, budget check, rate limiting, retries with backoff, cost and
// accounting, cache recording.
//
// Contract: Complete() either returns a response (fresh or cached, with original usage, cost
// and latency on a hit) or a status whose code says what happened: NOT_FOUND (unknown
// profile), INVALID_ARGUMENT (bad request, a request field the profile's provider cannot
// honour — named — or provider 400), PERMISSION_DENIED (provider refused the key),
// FAILED_PRECONDITION (replay miss, naming the key), RESOURCE_EXHAUSTED (sweep budget, before
// the call; IsBudgetExhausted; or the limiter's queue is full: IsAdmissionQueueFull, with
// a Retry-After), CANCELLED (the caller went away, or shutdown), DEADLINE_EXCEEDED,
// UNAVAILABLE (gave up after retries, with the last error). A provider's own error type/code/param/status ride along as a
// ProviderError payload (provider_error.h). The cache is used as EffectiveCachePolicy says.
// No status, response or log line contains an API key. Thread-safe.
#ifndef UAVFARM_LLM_GATEWAY_GATEWAY_H_
#define UAVFARM_LLM_GATEWAY_GATEWAY_H_

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "llm_gateway/accounting.h"
#include "llm_gateway/cache.h"
#include "llm_gateway/clock.h"
#include "llm_gateway/default_providers.h"
#include "llm_gateway/limiter.h"
#include "llm_gateway/providers/provider.h"
#include "uavfarm/v1/gateway_config.pb.h"
#include "uavfarm/v1/llm.pb.h"

namespace uavfarm::gateway {

struct GatewayOptions {
  v1::GatewayConfig config;  // Normalized by Create().
  ProviderRegistry providers = DefaultProviderRegistry();
  Clock* clock = RealClock::Get();  // Limiter windows and retry waits.
};

class Gateway {
 public:
  static absl::StatusOr<std::unique_ptr<Gateway>> Create(GatewayOptions options);
  ~Gateway();
  Gateway(const Gateway&) = delete;
  Gateway& operator=(const Gateway&) = delete;

  // `caller_deadline` is the transport's deadline (gRPC), combined with request.deadline_s.
  // With a non-null `stream`, a provider that can stream hands it each chunk as it arrives
  // (ProviderCall::stream); the call is admitted, retried before its first chunk, accounted
  // and cached like any other, and still returns the whole reply. Cache hits and providers
  // that cannot stream send no chunk: the caller plays the returned reply back instead. A call
  // whose stream broke after a chunk reached the caller fails without a retry.
  // `cancelled` says whether the caller has gone away (its connection closed, its RPC
  // cancelled): such a call leaves the limiter's queue without being sent, an attempt in
  // flight is aborted, and the call fails with CANCELLED. Unset = the caller always waits.
  absl::StatusOr<v1::CompleteResponse> Complete(
      const v1::CompleteRequest& request, absl::Time caller_deadline = absl::InfiniteFuture(),
      const StreamSink* stream = nullptr, const std::function<bool()>& cancelled = nullptr);

  // Whether profile `name` can serve (Provider::Check): NOT_FOUND for an unknown profile, else
  // the provider's verdict (a missing key, a refused key, an unreachable endpoint, an unknown
  // model), before any call of a sweep is spent.
  absl::Status CheckProfile(const std::string& name, absl::Time deadline);

  // Whether calls of profile `name` are answered with this process's CPU (synthetic, replay;
  // Provider::ComputesLocally); false for an unknown profile.
  bool ComputesLocally(const std::string& name) const;

  v1::StatsResponse Stats(const v1::StatsRequest& request);

  // Counters and gauges in the Prometheus text exposition format.
  std::string PrometheusMetrics();

  const v1::GatewayConfig& config() const { return config_; }
  ResponseCache& cache() { return *cache_; }

  // Fails queued and future calls with CANCELLED (server shutdown).
  void Shutdown();

 private:
  struct Profile {
    v1::ModelProfile config;
    v1::CacheMode cache_mode;
    std::unique_ptr<Provider> provider;
    std::unique_ptr<RateLimiter> limiter;
  };
  Gateway(v1::GatewayConfig config, Clock* clock, std::unique_ptr<ResponseCache> cache);

  absl::StatusOr<v1::CompleteResponse> CallProvider(Profile& profile,
                                                    const v1::CompleteRequest& request,
                                                    const v1::SamplingParams& params,
                                                    const std::string& key,
                                                    absl::Time deadline,
                                                    const StreamSink* stream,
                                                    const std::function<bool()>& cancelled);

  const v1::GatewayConfig config_;
  Clock* const clock_;
  std::unique_ptr<ResponseCache> cache_;
  Accounting accounting_;
  std::map<std::string, Profile> profiles_;
};

// Rough upper estimate of the prompt tokens of `request`, made before sending: BPE tokenizers
// average about four characters per token in English and code, so bytes / 3 plus per-message
// overhead over-estimates, which keeps the tpm limit and budgets on the safe side. Raw
// messages count by their JSON, and the extra fields (tools, schemas) count too.
int64_t EstimatePromptTokens(const v1::CompleteRequest& request);

// Completion tokens a call without max_tokens is assumed to be able to spend, for the budget
// reservation: the profile's max_completion_tokens, else kDefaultMaxCompletionTokens (the
// output limit of the larger non-reasoning models; reasoning models need their own).
inline constexpr int64_t kDefaultMaxCompletionTokens = 32768;
int64_t WorstCaseCompletionTokens(const v1::ModelProfile& profile);

// What a call may do with the cache: the request's policy, except that a replay profile always
// serves from the cache (it cannot call anyone), and that a request without a sample key that
// samples (effective temperature unset or > 0) is a REFRESH — a new sample, recorded in place
// of the old one — unless the profile sets reuse_unkeyed_samples.
v1::CachePolicy EffectiveCachePolicy(const v1::ModelProfile& profile,
                                     const v1::CompleteRequest& request,
                                     const v1::SamplingParams& params);

// USD cost of `usage` at the profile's prices (reasoning tokens are billed as output).
double CostUsd(const v1::ModelProfile& profile, int64_t prompt_tokens, int64_t completion_tokens);

}  // namespace uavfarm::gateway

#endif  // UAVFARM_LLM_GATEWAY_GATEWAY_H_
