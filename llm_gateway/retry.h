// Retry policy shared by all providers: exponential backoff with full jitter, floored by the
// provider's own hint (Retry-After, retry-after-ms, x-ratelimit-reset-requests/-tokens), which
// is read afresh from every failed attempt.
//
// Contract: waits are deterministic given the seed (the gateway seeds with the cache key), so
// a re-run sleeps the same; a provider hint is always honoured in full, even beyond the
// backoff cap — the caller bounds the total by the call's deadline instead.
#ifndef UAVFARM_LLM_GATEWAY_RETRY_H_
#define UAVFARM_LLM_GATEWAY_RETRY_H_

#include <cstdint>
#include <map>
#include <optional>
#include <random>
#include <string>

#include "absl/status/status.h"
#include "absl/strings/string_view.h"
#include "absl/time/time.h"

namespace uavfarm::gateway {

// Response headers with lower-cased names.
using HeaderMap = std::map<std::string, std::string>;

// "Retry-After": delta-seconds (fractional accepted) or an HTTP-date relative to `now`.
std::optional<absl::Duration> ParseRetryAfter(absl::string_view value, absl::Time now);

// "x-ratelimit-reset-*": Go-style durations as OpenAI sends them ("1s", "6m0s", "20ms",
// "1h2m3.5s"), or plain seconds.
std::optional<absl::Duration> ParseResetDuration(absl::string_view value);

// The wait the provider asked for in these headers, if any: retry-after-ms and Retry-After,
// and for a rate-limited response also the reset of whichever x-ratelimit budget is exhausted
// (both when the headers do not say). Takes the largest: each of them is a "not before".
std::optional<absl::Duration> RetryHintFromHeaders(const HeaderMap& headers, absl::Time now,
                                                   bool rate_limited);

// The provider's last "not before" carried on a final error (a status payload), so a front can
// pass it on (the HTTP front as Retry-After) without parsing messages.
void SetRetryAfter(absl::Status* status, absl::Duration wait);
std::optional<absl::Duration> RetryAfterOf(const absl::Status& status);

// The jitter seed for a call: the first 64 bits of its hex cache key.
uint64_t BackoffSeed(const std::string& hex_cache_key);

class Backoff {
 public:
  Backoff(absl::Duration initial, absl::Duration max, uint64_t seed)
      : initial_(initial), max_(max), rng_(seed) {}

  // The wait before retry number `retry` (0-based): uniform in [0, min(max, initial * 2^retry)]
  // (full jitter), but at least `hint` when the provider gave one.
  absl::Duration Next(int retry, std::optional<absl::Duration> hint);

  // The ceiling of the jitter range for retry number `retry`.
  absl::Duration Ceiling(int retry) const;

 private:
  absl::Duration initial_;
  absl::Duration max_;
  std::mt19937_64 rng_;
};

}  // namespace uavfarm::gateway

#endif  // UAVFARM_LLM_GATEWAY_RETRY_H_
