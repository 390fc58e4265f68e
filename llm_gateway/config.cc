#include "llm_gateway/config.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <set>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "base/file.h"
#include "base/textproto.h"

namespace uavfarm::gateway {

bool IsReasoningEffortWord(absl::string_view effort) {
  if (effort.empty() || effort.size() > 32) return false;
  for (char c : effort) {
    if (!absl::ascii_islower(c) && c != '_') return false;
  }
  return true;
}
namespace {

absl::Status ProfileError(const v1::ModelProfile& p, absl::string_view field,
                          absl::string_view problem) {
  return absl::InvalidArgumentError(
      absl::StrCat("gateway config: profile '", p.name(), "': ", field, ": ", problem));
}

bool IsFiniteNonNegative(double v) { return std::isfinite(v) && v >= 0; }

absl::Status NormalizeProfile(v1::ModelProfile* p) {
  if (p->name().empty()) {
    return absl::InvalidArgumentError("gateway config: a profile has an empty name");
  }
  if (p->provider().empty()) return ProfileError(*p, "provider", "must be set");
  if (p->provider() == "openai") {
    if (p->base_url().empty()) return ProfileError(*p, "base_url", "must be set");
    if (p->model().empty()) return ProfileError(*p, "model", "must be set");
    if (!absl::StartsWith(p->base_url(), "http://") &&
        !absl::StartsWith(p->base_url(), "https://")) {
      return ProfileError(*p, "base_url", "must start with http:// or https://");
    }
  }
  while (!p->base_url().empty() && p->base_url().back() == '/') {
    p->mutable_base_url()->pop_back();
  }
  if (!p->api_key_env().empty() && !p->api_key_file().empty()) {
    return ProfileError(*p, "api_key_env/api_key_file", "set at most one of them");
  }
  struct NonNegative {
    const char* name;
    double value;
  } checks[] = {{"rpm", p->rpm()},
                {"tpm", p->tpm()},
                {"limit_window_s", p->limit_window_s()},
                {"timeout_s", p->timeout_s()},
                {"attempt_timeout_s", p->attempt_timeout_s()},
                {"backoff_initial_s", p->backoff_initial_s()},
                {"backoff_max_s", p->backoff_max_s()},
                {"usd_per_mtok_input", p->usd_per_mtok_input()},
                {"usd_per_mtok_output", p->usd_per_mtok_output()}};
  for (const auto& c : checks) {
    if (!IsFiniteNonNegative(c.value)) {
      return ProfileError(*p, c.name, absl::StrCat("must be a finite number >= 0, got ", c.value));
    }
  }
  if (p->rpm() > 0 && p->rpm() < 1) return ProfileError(*p, "rpm", "must be 0 (none) or >= 1");
  if (p->max_concurrency() < 0) return ProfileError(*p, "max_concurrency", "must be >= 0");
  if (p->completion_tokens_estimate() < 0) {
    return ProfileError(*p, "completion_tokens_estimate", "must be >= 0");
  }
  if (p->max_completion_tokens() < 0) {
    return ProfileError(*p, "max_completion_tokens", "must be >= 0");
  }
  if (p->max_concurrency() == 0) p->set_max_concurrency(16);
  if (p->max_queued() < 0) return ProfileError(*p, "max_queued", "must be >= 0");
  if (p->rpm_burst() < 0) return ProfileError(*p, "rpm_burst", "must be >= 0");
  if (p->max_queued() == 0) p->set_max_queued(std::max(64, 8 * p->max_concurrency()));
  if (p->rpm_burst() == 0 && p->rpm() > 0) {
    p->set_rpm_burst(std::max(1, static_cast<int>(p->rpm() / 10)));
  }
  if (p->limit_window_s() == 0) p->set_limit_window_s(60);
  if (p->timeout_s() == 0) p->set_timeout_s(120);
  // A hung attempt must not use up the whole call: by default an attempt gets half the call's
  // time, so one retry fits. Not capped: a long timeout_s says this profile's calls are slow.
  if (p->attempt_timeout_s() == 0) p->set_attempt_timeout_s(p->timeout_s() / 2);
  // Negative (no retries) stays negative: a config is normalized again when a gateway starts
  // from it, and 0 there would read as "the default, 4".
  if (p->max_retries() == 0) p->set_max_retries(4);
  if (p->backoff_initial_s() == 0) p->set_backoff_initial_s(0.5);
  if (p->backoff_max_s() == 0) p->set_backoff_max_s(30);
  if (p->completion_tokens_estimate() == 0) p->set_completion_tokens_estimate(1024);
  if (p->provider() == "replay" && p->recorded_provider().empty()) {
    p->set_recorded_provider("openai");
  }
  const v1::SamplingParams& d = p->default_params();
  if (d.has_reasoning_effort() && !IsReasoningEffortWord(d.reasoning_effort())) {
    return ProfileError(*p, "default_params.reasoning_effort",
                        absl::StrCat("must be a word such as low, medium or high, got '",
                                     d.reasoning_effort(), "'"));
  }
  if (d.has_max_tokens() && d.max_tokens() <= 0) {
    return ProfileError(*p, "default_params.max_tokens", "must be > 0");
  }
  return absl::OkStatus();
}

}  // namespace

absl::Status NormalizeGatewayConfig(v1::GatewayConfig* config) {
  if (config->profiles().empty()) {
    return absl::InvalidArgumentError("gateway config: no profiles configured");
  }
  if (!IsFiniteNonNegative(config->default_sweep_budget_usd())) {
    return absl::InvalidArgumentError(
        "gateway config: default_sweep_budget_usd must be a finite number >= 0");
  }
  std::set<std::string> names;
  for (v1::ModelProfile& p : *config->mutable_profiles()) {
    if (absl::Status s = NormalizeProfile(&p); !s.ok()) return s;
    if (!names.insert(p.name()).second) {
      return absl::InvalidArgumentError(
          absl::StrCat("gateway config: profile name '", p.name(), "' is used twice"));
    }
    if (p.provider() == "replay" && EffectiveCacheMode(*config, p) == v1::CACHE_OFF) {
      return ProfileError(p, "cache_mode",
                          "a replay profile serves only from the cache; the cache cannot be off");
    }
  }
  return absl::OkStatus();
}

v1::CacheMode EffectiveCacheMode(const v1::GatewayConfig& config, const v1::ModelProfile& p) {
  v1::CacheMode mode = p.cache_mode();
  if (mode == v1::CACHE_MODE_UNSPECIFIED) mode = config.cache_mode();
  if (mode == v1::CACHE_MODE_UNSPECIFIED) mode = v1::CACHE_READ_WRITE;
  return mode;
}

absl::StatusOr<v1::GatewayConfig> ParseGatewayConfig(absl::string_view text,
                                                     absl::string_view origin) {
  v1::GatewayConfig config;
  if (absl::Status s = base::ParseTextProto(text, origin, &config); !s.ok()) return s;
  if (absl::Status s = NormalizeGatewayConfig(&config); !s.ok()) {
    return absl::Status(s.code(), absl::StrCat(origin, ": ", s.message()));
  }
  return config;
}

absl::StatusOr<v1::GatewayConfig> LoadGatewayConfig(const std::string& path) {
  absl::StatusOr<std::string> text = base::ReadFile(path);
  if (!text.ok()) {
    return absl::NotFoundError(absl::StrCat("gateway config: cannot open '", path, "'"));
  }
  return ParseGatewayConfig(*text, path);
}

absl::StatusOr<std::string> ResolveApiKey(const v1::ModelProfile& profile) {
  if (!profile.api_key_env().empty()) {
    const char* value = std::getenv(profile.api_key_env().c_str());
    if (value == nullptr || *value == '\0') {
      return absl::FailedPreconditionError(
          absl::StrCat("profile '", profile.name(), "': environment variable ",
                       profile.api_key_env(), " (its API key) is not set"));
    }
    return std::string(absl::StripAsciiWhitespace(value));
  }
  if (!profile.api_key_file().empty()) {
    absl::StatusOr<std::string> text = base::ReadFile(profile.api_key_file());
    if (!text.ok()) {
      return absl::FailedPreconditionError(absl::StrCat(
          "profile '", profile.name(), "': cannot read key file '", profile.api_key_file(), "'"));
    }
    std::string key(absl::StripAsciiWhitespace(*text));
    if (key.empty()) {
      return absl::FailedPreconditionError(absl::StrCat(
          "profile '", profile.name(), "': key file '", profile.api_key_file(), "' is empty"));
    }
    return key;
  }
  return std::string();
}

}  // namespace uavfarm::gateway
