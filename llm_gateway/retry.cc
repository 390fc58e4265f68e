#include "llm_gateway/retry.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/ascii.h"
#include "absl/strings/cord.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"

namespace uavfarm::gateway {
namespace {

std::optional<absl::Duration> NonNegativeSeconds(absl::string_view text) {
  double seconds = 0;
  if (!absl::SimpleAtod(text, &seconds) || !std::isfinite(seconds) || seconds < 0) {
    return std::nullopt;
  }
  return absl::Seconds(seconds);
}

std::optional<absl::Duration> Header(const HeaderMap& headers, const std::string& name,
                                     std::optional<absl::Duration> (*parse)(absl::string_view)) {
  auto it = headers.find(name);
  if (it == headers.end()) return std::nullopt;
  return parse(it->second);
}

bool IsZero(const HeaderMap& headers, const std::string& name) {
  auto it = headers.find(name);
  if (it == headers.end()) return false;
  int64_t v = 0;
  return absl::SimpleAtoi(absl::StripAsciiWhitespace(it->second), &v) && v <= 0;
}

void TakeMax(std::optional<absl::Duration>* best, std::optional<absl::Duration> d) {
  if (d && (!*best || *d > **best)) *best = d;
}

}  // namespace

std::optional<absl::Duration> ParseRetryAfter(absl::string_view value, absl::Time now) {
  value = absl::StripAsciiWhitespace(value);
  if (auto seconds = NonNegativeSeconds(value)) return seconds;
  absl::Time when;
  std::string error;
  if (absl::ParseTime("%a, %d %b %Y %H:%M:%S GMT", std::string(value), absl::UTCTimeZone(),
                      &when, &error)) {
    return std::max(absl::ZeroDuration(), when - now);
  }
  return std::nullopt;
}

std::optional<absl::Duration> ParseResetDuration(absl::string_view value) {
  value = absl::StripAsciiWhitespace(value);
  if (auto seconds = NonNegativeSeconds(value)) return seconds;
  absl::Duration d;
  if (absl::ParseDuration(value, &d) && d >= absl::ZeroDuration() && d != absl::InfiniteDuration()) {
    return d;
  }
  return std::nullopt;
}

std::optional<absl::Duration> RetryHintFromHeaders(const HeaderMap& headers, absl::Time now,
                                                   bool rate_limited) {
  std::optional<absl::Duration> hint;
  if (auto it = headers.find("retry-after-ms"); it != headers.end()) {
    if (auto ms = NonNegativeSeconds(absl::StripAsciiWhitespace(it->second))) {
      TakeMax(&hint, *ms / 1000);
    }
  }
  if (auto it = headers.find("retry-after"); it != headers.end()) {
    TakeMax(&hint, ParseRetryAfter(it->second, now));
  }
  if (!rate_limited) return hint;
  // The reset of an exhausted budget says when sending can resume; when the provider does not
  // say which budget ran out, both resets count.
  const bool requests_known = headers.count("x-ratelimit-remaining-requests") > 0;
  const bool tokens_known = headers.count("x-ratelimit-remaining-tokens") > 0;
  const bool unknown = !requests_known && !tokens_known;
  if (unknown || IsZero(headers, "x-ratelimit-remaining-requests")) {
    TakeMax(&hint, Header(headers, "x-ratelimit-reset-requests", ParseResetDuration));
  }
  if (unknown || IsZero(headers, "x-ratelimit-remaining-tokens")) {
    TakeMax(&hint, Header(headers, "x-ratelimit-reset-tokens", ParseResetDuration));
  }
  return hint;
}

namespace {
constexpr char kRetryAfterPayload[] = "type.uavfarm.dev/gateway.retry_after_s";
}  // namespace

void SetRetryAfter(absl::Status* status, absl::Duration wait) {
  if (status->ok()) return;
  status->SetPayload(kRetryAfterPayload,
                     absl::Cord(absl::StrCat(absl::ToDoubleSeconds(
                         std::max(absl::ZeroDuration(), wait)))));
}

std::optional<absl::Duration> RetryAfterOf(const absl::Status& status) {
  const auto payload = status.GetPayload(kRetryAfterPayload);  // absl::optional here.
  if (!payload) return std::nullopt;
  return NonNegativeSeconds(std::string(*payload));
}

uint64_t BackoffSeed(const std::string& hex_cache_key) {
  uint64_t seed = 0;
  for (size_t i = 0; i < 16 && i < hex_cache_key.size(); ++i) {
    const char c = hex_cache_key[i];
    const int digit = (c >= '0' && c <= '9') ? c - '0' : (c >= 'a' && c <= 'f') ? c - 'a' + 10 : 0;
    seed = seed * 16 + static_cast<uint64_t>(digit);
  }
  return seed;
}

absl::Duration Backoff::Ceiling(int retry) const {
  const double factor = std::ldexp(1.0, std::min(retry, 30));
  return std::min(max_, initial_ * factor);
}

absl::Duration Backoff::Next(int retry, std::optional<absl::Duration> hint) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const absl::Duration jittered = Ceiling(retry) * unit(rng_);
  if (hint && *hint > jittered) return *hint;
  return jittered;
}

}  // namespace uavfarm::gateway
