#include "llm_gateway/gateway.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "base/proto_utf8.h"
#include "llm_gateway/cache_key.h"
#include "llm_gateway/config.h"
#include "llm_gateway/log.h"
#include "llm_gateway/provider_error.h"
#include "llm_gateway/request_fields.h"
#include "llm_gateway/retry.h"

namespace uavfarm::gateway {
namespace {

absl::Status ValidateRequest(const v1::CompleteRequest& r) {
  static const std::set<std::string>* roles =
      new std::set<std::string>{"system", "developer", "user", "assistant"};
  if (r.messages().empty()) {
    return absl::InvalidArgumentError(
        absl::StrCat("profile '", r.profile(), "': the request has no messages"));
  }
  for (int i = 0; i < r.messages_size(); ++i) {
    // A tool result (or a legacy function result) needs its raw form (tool_call_id, name).
    const bool raw_result = !r.messages(i).raw_json().empty() &&
                            (r.messages(i).role() == "tool" || r.messages(i).role() == "function");
    if (roles->count(r.messages(i).role()) == 0 && !raw_result) {
      return absl::InvalidArgumentError(absl::StrCat(
          "messages[", i, "].role is '", r.messages(i).role(),
          "'; expected system, developer, user or assistant"));
    }
  }
  if (!std::isfinite(r.deadline_s()) || r.deadline_s() < 0) {
    return absl::InvalidArgumentError("deadline_s must be a finite number >= 0");
  }
  if (r.has_sweep_budget_usd() &&
      (!std::isfinite(r.sweep_budget_usd()) || r.sweep_budget_usd() < 0)) {
    return absl::InvalidArgumentError("sweep_budget_usd must be a finite number >= 0");
  }
  const v1::SamplingParams& p = r.params();
  if (p.has_temperature() && !(p.temperature() >= 0 && p.temperature() <= 2)) {
    return absl::InvalidArgumentError(
        absl::StrCat("params.temperature must be in [0, 2], got ", p.temperature()));
  }
  if (p.has_top_p() && !(p.top_p() > 0 && p.top_p() <= 1)) {
    return absl::InvalidArgumentError(
        absl::StrCat("params.top_p must be in (0, 1], got ", p.top_p()));
  }
  if (p.has_max_tokens() && p.max_tokens() <= 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("params.max_tokens must be > 0, got ", p.max_tokens()));
  }
  if (p.has_reasoning_effort() && !IsReasoningEffortWord(p.reasoning_effort())) {
    return absl::InvalidArgumentError(
        absl::StrCat("params.reasoning_effort must be a word such as low, medium or high, got '",
                     p.reasoning_effort(), "'"));
  }
  return absl::OkStatus();
}

AttemptResult ResultOf(const AttemptOutcome& o) {
  if (o.ok()) return AttemptResult::kSuccess;
  if (o.status.code() == absl::StatusCode::kCancelled) return AttemptResult::kCancelled;
  if (o.failure == FailureKind::kRateLimited) return AttemptResult::kRateLimited;
  if (o.failure == FailureKind::kServerError) return AttemptResult::kServerError;
  return AttemptResult::kOtherFailure;
}

std::string Seconds(absl::Duration d) {
  return absl::StrFormat("%.3fs", absl::ToDoubleSeconds(d));
}

// Stands in for a profile whose API key could not be read, so one missing key does not keep
// the other profiles from serving; every call fails with the reason.
class MissingKeyProvider : public Provider {
 public:
  explicit MissingKeyProvider(absl::Status reason) : reason_(std::move(reason)) {}
  AttemptOutcome Attempt(const ProviderCall&) override { return AttemptOutcome::Fatal(reason_); }
  bool Metered() const override { return false; }
  absl::Status Check(absl::Time) override { return reason_; }
  bool ForwardsRequestFields() const override { return true; }  // Its calls fail anyway.

 private:
  const absl::Status reason_;
};

// A provider that cannot forward extra fields or raw messages refuses a call that uses them
// (except the harmless few), naming them, rather than answer as if they had not been sent.
absl::Status RefuseUnforwardable(const v1::ModelProfile& profile, const Provider& provider,
                                 const v1::CompleteRequest& request) {
  if (provider.ForwardsRequestFields()) return absl::OkStatus();
  const std::vector<std::string> fields = UnforwardableFields(request);
  if (fields.empty()) return absl::OkStatus();
  return absl::InvalidArgumentError(absl::StrCat(
      "profile '", profile.name(), "' (provider ", profile.provider(),
      ") cannot honour request field", fields.size() > 1 ? "s" : "", " '",
      absl::StrJoin(fields, "', '"), "'"));
}

// What a call may cost, estimated before it is sent.
struct CallEstimate {
  int64_t prompt_tokens;
  // The budget reserves the worst case, not the typical one: a reply may run to the model's
  // completion limit when the request sets no max_tokens.
  int64_t completion_worst_case;
  int64_t tokens;  // What the limiter admits against (prompt + typical completion).
  double cost_usd;  // The worst case's.
};

CallEstimate EstimateCall(const v1::CompleteRequest& request, const v1::SamplingParams& params,
                          const v1::ModelProfile& config) {
  CallEstimate e;
  e.prompt_tokens = EstimatePromptTokens(request);
  // n choices are n completions (and the prompt billed once).
  const int64_t choices = RequestedChoices(request);
  const int64_t completion_estimate =
      choices *
      (params.has_max_tokens() ? params.max_tokens() : config.completion_tokens_estimate());
  e.tokens = e.prompt_tokens + completion_estimate;
  e.completion_worst_case =
      choices * (params.has_max_tokens() ? params.max_tokens() : WorstCaseCompletionTokens(config));
  e.cost_usd = CostUsd(config, e.prompt_tokens, e.completion_worst_case);
  return e;
}

// NormalizeGatewayConfig gives every profile an attempt timeout, so a hung attempt is cut and
// retried instead of using up the whole call.
absl::Time AttemptDeadline(const v1::ModelProfile& config, absl::Time started,
                           absl::Time deadline) {
  if (config.attempt_timeout_s() <= 0) return deadline;
  return std::min(deadline, started + absl::Seconds(config.attempt_timeout_s()));
}

// A stream without usage: the tokens are unknown, so the call keeps its reservation (the worst
// case) as its spend; the usage reported is the estimate.
void ChargeWorstCaseForUnreportedUsage(const CallEstimate& estimate,
                                       const v1::ModelProfile& config, const std::string& key,
                                       ProviderReply& reply) {
  reply.prompt_tokens = estimate.prompt_tokens;
  reply.completion_tokens = estimate.completion_worst_case;
  LogLine(base::LogLevel::kWarning,
          absl::StrCat("stream profile=", config.name(), " key=", key.substr(0, 12),
                       " reported no usage; charged the reserved worst case"));
}

// Settles a metered call's reservation against what it spent, however the call ends.
struct SettleOnExit {
  Accounting& accounting;
  const std::string& sweep;
  double estimate;
  double& spent;
  bool active;
  ~SettleOnExit() {
    if (active) accounting.Settle(sweep, estimate, spent);
  }
};

// `status` with the previous attempt's error appended, if there was one.
absl::Status WithLastError(const absl::Status& status, const absl::Status& last_error) {
  if (last_error.ok()) return status;
  return absl::Status(status.code(),
                      absl::StrCat(status.message(), "; last error: ", last_error.message()));
}

// The response of a successful attempt.
v1::CompleteResponse ResponseOf(AttemptOutcome& outcome, const v1::ModelProfile& config,
                                const std::string& key, int attempt, absl::Duration latency,
                                absl::Duration queued, double spent) {
  v1::CompleteResponse response;
  response.set_content(std::move(outcome.reply.content));
  response.mutable_usage()->set_prompt_tokens(outcome.reply.prompt_tokens);
  response.mutable_usage()->set_completion_tokens(outcome.reply.completion_tokens);
  response.mutable_usage()->set_reasoning_tokens(outcome.reply.reasoning_tokens);
  response.set_cost_usd(spent);
  response.set_latency_s(outcome.reply.latency_s > 0 ? outcome.reply.latency_s
                                                      : absl::ToDoubleSeconds(latency));
  response.set_attempts(attempt);
  response.set_cache_hit(false);
  response.set_model(outcome.reply.model.empty() ? config.model() : outcome.reply.model);
  response.set_finish_reason(std::move(outcome.reply.finish_reason));
  response.set_provider_json(std::move(outcome.reply.provider_json));
  response.set_provider_request_id(std::move(outcome.reply.request_id));
  response.set_cache_key(key);
  response.set_queued_s(absl::ToDoubleSeconds(queued));
  return response;
}

// Why a call stopped retrying because the next attempt would start after `deadline`.
absl::Status RetryPastDeadlineError(const v1::ModelProfile& config, const AttemptOutcome& outcome,
                                    absl::Duration wait, absl::Duration left, int attempt,
                                    const absl::Status& last_error) {
  absl::Status late = absl::DeadlineExceededError(absl::StrCat(
      "profile '", config.name(), "': the next retry would start after the deadline (",
      outcome.retry_hint ? "provider asked to wait " : "backoff ", Seconds(wait), ", ",
      Seconds(std::max(absl::ZeroDuration(), left)), " left) after ", attempt,
      " attempt(s); last error: ", last_error.message()));
  if (outcome.retry_hint) SetRetryAfter(&late, *outcome.retry_hint);
  if (std::optional<ProviderError> said = ProviderErrorOf(last_error)) {
    SetProviderError(&late, *said);
  }
  return late;
}

// Why a call gave up after `max_attempts` attempts.
absl::Status GaveUpError(const v1::ModelProfile& config, int max_attempts,
                         const absl::Status& last_error,
                         const std::optional<absl::Duration>& last_hint) {
  absl::Status gave_up = absl::UnavailableError(absl::StrCat(
      "profile '", config.name(), "': gave up after ", max_attempts,
      " attempts; last error: ", last_error.message()));
  // The caller learns when the provider would take calls again (the HTTP front's Retry-After)
  // and what it said last (its error type and code).
  if (last_hint) SetRetryAfter(&gave_up, *last_hint);
  if (std::optional<ProviderError> said = ProviderErrorOf(last_error)) {
    SetProviderError(&gave_up, *said);
  }
  return gave_up;
}

// Sleeps the backoff `wait` before retry `attempt`; CANCELLED if the caller goes away meanwhile
// (a caller that goes away during the backoff is not retried for).
absl::Status BackOff(Clock& clock, absl::Duration wait, const std::function<bool()>& cancelled,
                     const v1::ModelProfile& config, int attempt, const absl::Status& last_error) {
  if (!cancelled) {
    clock.SleepFor(wait);
    return absl::OkStatus();
  }
  for (const absl::Time until = clock.Now() + wait; clock.Now() < until;) {
    if (cancelled()) {
      return absl::CancelledError(absl::StrCat("profile '", config.name(),
                                               "': the caller went away before retry ",
                                               attempt, "; last error: ", last_error.message()));
    }
    clock.SleepFor(std::min(until - clock.Now(), absl::Milliseconds(100)));
  }
  return absl::OkStatus();
}

}  // namespace

v1::CachePolicy EffectiveCachePolicy(const v1::ModelProfile& profile,
                                     const v1::CompleteRequest& request,
                                     const v1::SamplingParams& params) {
  // A replay profile cannot call anyone: it serves what was recorded, whatever was asked.
  if (profile.provider() == "replay") return v1::CACHE_POLICY_DEFAULT;
  if (request.cache_policy() != v1::CACHE_POLICY_DEFAULT) return request.cache_policy();
  // Without a sample key, identical requests share a key; one that samples is a new sample
  // each time unless the profile says such requests may share one answer.
  const bool samples = !params.has_temperature() || params.temperature() > 0;
  if (request.sample_key().empty() && samples && !profile.reuse_unkeyed_samples()) {
    return v1::CACHE_POLICY_REFRESH;
  }
  return v1::CACHE_POLICY_DEFAULT;
}

int64_t EstimatePromptTokens(const v1::CompleteRequest& request) {
  int64_t tokens = 3;  // Reply priming.
  for (const v1::ChatMessage& m : request.messages()) {
    // A raw message's JSON holds what the provider reads (tool calls and their arguments).
    const size_t text = m.raw_json().empty() ? m.content().size() + m.role().size() + 2
                                             : m.raw_json().size();
    tokens += 4 + static_cast<int64_t>(text / 3);
  }
  // Tool definitions, response schemas and stop lists are prompt too.
  tokens += static_cast<int64_t>(request.extra_json().size() / 3);
  return tokens;
}

int64_t WorstCaseCompletionTokens(const v1::ModelProfile& profile) {
  return profile.max_completion_tokens() > 0 ? profile.max_completion_tokens()
                                             : kDefaultMaxCompletionTokens;
}

double CostUsd(const v1::ModelProfile& profile, int64_t prompt_tokens, int64_t completion_tokens) {
  return (static_cast<double>(prompt_tokens) * profile.usd_per_mtok_input() +
          static_cast<double>(completion_tokens) * profile.usd_per_mtok_output()) /
         1e6;
}

Gateway::Gateway(v1::GatewayConfig config, Clock* clock, std::unique_ptr<ResponseCache> cache)
    : config_(std::move(config)),
      clock_(clock),
      cache_(std::move(cache)),
      accounting_(config_.default_sweep_budget_usd(), cache_.get()) {}

Gateway::~Gateway() { Shutdown(); }

absl::StatusOr<std::unique_ptr<Gateway>> Gateway::Create(GatewayOptions options) {
  if (absl::Status s = NormalizeGatewayConfig(&options.config); !s.ok()) return s;
  absl::StatusOr<std::unique_ptr<ResponseCache>> cache =
      ResponseCache::Open(options.config.cache_path());
  if (!cache.ok()) return cache.status();
  std::unique_ptr<Gateway> gateway(
      new Gateway(options.config, options.clock, *std::move(cache)));
  // Spend is kept beside the cache, so a restarted gateway keeps enforcing its budgets.
  if (absl::Status s = gateway->accounting_.LoadJournal(); !s.ok()) return s;
  for (const v1::ModelProfile& p : gateway->config_.profiles()) {
    absl::StatusOr<std::string> key = ResolveApiKey(p);
    absl::StatusOr<std::unique_ptr<Provider>> provider;
    if (key.ok()) {
      ProviderContext context{*key, options.clock};
      provider = options.providers.Create(p, context);
      if (!provider.ok()) return provider.status();
    } else {
      if (!options.providers.Has(p.provider())) {
        return options.providers.Create(p, ProviderContext{"", options.clock}).status();
      }
      LogLine(base::LogLevel::kWarning,
              absl::StrCat("profile '", p.name(), "' cannot serve: ", key.status().message()));
      provider = std::unique_ptr<Provider>(new MissingKeyProvider(key.status()));
    }
    Profile& profile = gateway->profiles_[p.name()];
    profile.config = p;
    profile.cache_mode = EffectiveCacheMode(gateway->config_, p);
    profile.provider = *std::move(provider);
    LimiterOptions limits;
    limits.profile = p.name();
    limits.rpm = p.rpm();
    limits.tpm = p.tpm();
    limits.window = absl::Seconds(p.limit_window_s());
    limits.max_concurrency = p.max_concurrency();
    limits.rpm_burst = p.rpm_burst();
    limits.max_queued = p.max_queued();
    profile.limiter = std::make_unique<RateLimiter>(limits, options.clock);
  }
  return gateway;
}

absl::Status Gateway::CheckProfile(const std::string& name, absl::Time deadline) {
  auto it = profiles_.find(name);
  if (it == profiles_.end()) {
    std::vector<std::string> names;
    for (const auto& [configured, p] : profiles_) names.push_back(configured);
    return absl::NotFoundError(absl::StrCat("unknown model profile '", name,
                                            "'; configured: ", absl::StrJoin(names, ", ")));
  }
  absl::Status s = it->second.provider->Check(deadline);
  if (!s.ok()) {
    LogLine(base::LogLevel::kWarning,
            absl::StrCat("check profile=", name, " status=", absl::StatusCodeToString(s.code()),
                         " error=", s.message()));
  }
  return s;
}

bool Gateway::ComputesLocally(const std::string& name) const {
  auto it = profiles_.find(name);
  return it != profiles_.end() && it->second.provider->ComputesLocally();
}

void Gateway::Shutdown() {
  for (auto& [name, profile] : profiles_) profile.limiter->Shutdown();
}

absl::StatusOr<v1::CompleteResponse> Gateway::Complete(const v1::CompleteRequest& request,
                                                       absl::Time caller_deadline,
                                                       const StreamSink* stream,
                                                       const std::function<bool()>& cancelled) {
  auto it = profiles_.find(request.profile());
  if (it == profiles_.end()) {
    std::vector<std::string> names;
    for (const auto& [name, p] : profiles_) names.push_back(name);
    return absl::NotFoundError(absl::StrCat("unknown model profile '", request.profile(),
                                            "'; configured: ", absl::StrJoin(names, ", ")));
  }
  Profile& profile = it->second;
  if (absl::Status s = ValidateRequest(request); !s.ok()) return s;
  if (absl::Status s = ValidateRequestFields(request); !s.ok()) return s;
  if (absl::Status s = RefuseUnforwardable(profile.config, *profile.provider, request); !s.ok()) {
    return s;
  }
  const v1::SamplingParams params = EffectiveParams(request, profile.config);
  const v1::CachePolicy policy = EffectiveCachePolicy(profile.config, request, params);
  const std::string material = CanonicalKeyMaterial(profile.config, request, params);
  const std::string key = Sha256Hex(material);
  const std::string& sweep = request.sweep_id();
  const std::string& name = profile.config.name();

  if (profile.cache_mode != v1::CACHE_OFF && policy == v1::CACHE_POLICY_DEFAULT) {
    absl::StatusOr<std::optional<v1::CompleteResponse>> hit = cache_->Get(key);
    if (!hit.ok()) return hit.status();
    if (hit->has_value()) {
      accounting_.CacheHit(name, sweep);
      v1::CompleteResponse response = **std::move(hit);
      response.set_cache_hit(true);
      response.set_attempts(0);
      response.clear_queued_s();
      LogLine(base::LogLevel::kVerbose, absl::StrCat("complete profile=", name, " sweep=", sweep,
                                                     " key=", key.substr(0, 12), " cache=hit"));
      return response;
    }
  }

  const absl::Duration timeout = request.deadline_s() > 0
                                     ? absl::Seconds(request.deadline_s())
                                     : absl::Seconds(profile.config.timeout_s());
  const absl::Time deadline = std::min(caller_deadline, clock_->Now() + timeout);
  absl::StatusOr<v1::CompleteResponse> response =
      CallProvider(profile, request, params, key, deadline, stream, cancelled);
  if (response.ok()) {
    // A reply that is not UTF-8 could neither cross gRPC (the caller fails to parse it and
    // retries) nor go into a result: each bad sequence becomes U+FFFD, and the log says where.
    if (const std::vector<std::string> fields = base::MakeValidUtf8Fields(&*response);
        !fields.empty()) {
      LogLine(base::LogLevel::kWarning,
              absl::StrCat("complete profile=", name, " sweep=", sweep, " key=", key.substr(0, 12),
                           " invalid UTF-8 replaced with U+FFFD in ", absl::StrJoin(fields, ", ")));
    }
  }
  if (!response.ok()) {
    accounting_.Failed(name, sweep);
    LogLine(base::LogLevel::kWarning,
            absl::StrCat("complete profile=", name, " sweep=", sweep, " key=", key.substr(0, 12),
                         " status=", absl::StatusCodeToString(response.status().code()),
                         " error=", response.status().message()));
    return response;
  }
  if (profile.cache_mode == v1::CACHE_READ_WRITE && policy != v1::CACHE_POLICY_NO_STORE) {
    CacheEntryInfo info{name, sweep, material};
    // The wait and the provider's request id belong to this call, not to the reply: a replay
    // must not report them.
    v1::CompleteResponse stored = *response;
    stored.clear_queued_s();
    stored.clear_provider_request_id();
    if (absl::Status s = cache_->Put(key, info, stored,
                                     /*replace=*/policy == v1::CACHE_POLICY_REFRESH);
        !s.ok()) {
      // The caller still gets its answer; a lost cache entry costs only a repeat call.
      LogLine(base::LogLevel::kWarning,
              absl::StrCat("cache put failed for key=", key.substr(0, 12), ": ", s.message()));
    }
  }
  LogLine(base::LogLevel::kVerbose,
          absl::StrCat("complete profile=", name, " sweep=", sweep, " key=", key.substr(0, 12),
                       " attempts=", response->attempts(),
                       " latency=", absl::StrFormat("%.3fs", response->latency_s()),
                       " cost_usd=", absl::StrFormat("%.6f", response->cost_usd()),
                       policy == v1::CACHE_POLICY_DEFAULT   ? ""
                       : policy == v1::CACHE_POLICY_REFRESH ? " cache=refresh"
                                                            : " cache=no-store",
                       response->provider_request_id().empty() ? "" : " provider_request_id=",
                       response->provider_request_id()));
  return response;
}

absl::StatusOr<v1::CompleteResponse> Gateway::CallProvider(Profile& profile,
                                                           const v1::CompleteRequest& request,
                                                           const v1::SamplingParams& params,
                                                           const std::string& key,
                                                           absl::Time deadline,
                                                           const StreamSink* stream,
                                                           const std::function<bool()>& cancelled) {
  const v1::ModelProfile& config = profile.config;
  const std::string& sweep = request.sweep_id();
  const bool metered = profile.provider->Metered();
  const CallEstimate estimate = EstimateCall(request, params, config);

  std::optional<double> budget;
  if (request.has_sweep_budget_usd()) budget = request.sweep_budget_usd();
  if (metered) {
    if (absl::Status s = accounting_.Reserve(config.name(), sweep, budget, estimate.cost_usd);
        !s.ok()) {
      return s;
    }
  }
  double spent = 0;
  SettleOnExit settle{accounting_, sweep, estimate.cost_usd, spent, metered};

  Backoff backoff(absl::Seconds(config.backoff_initial_s()), absl::Seconds(config.backoff_max_s()),
                  BackoffSeed(key));
  const int max_attempts = metered ? 1 + std::max(0, config.max_retries()) : 1;
  const absl::Duration min_time_left = (deadline - clock_->Now()) / 10;
  absl::Status last_error;
  std::optional<absl::Duration> last_hint;  // The provider's, from the latest failed attempt.
  absl::Duration queued;
  for (int attempt = 1; attempt <= max_attempts; ++attempt) {
    Permit permit;
    if (metered) {
      accounting_.Queued(config.name(), sweep, +1);
      // A call is not sent with less than a tenth of its time budget left: it would most
      // likely time out after using a slot of the provider's window.
      const absl::Time queued_at = clock_->Now();
      AcquireOptions admission;
      admission.min_time_left = min_time_left;
      admission.cancelled = cancelled;
      admission.retry = attempt > 1;  // An admitted call's retry is not turned away.
      absl::StatusOr<Permit> admitted =
          profile.limiter->Acquire(sweep, estimate.tokens, deadline, admission);
      accounting_.Queued(config.name(), sweep, -1);
      queued += clock_->Now() - queued_at;
      if (!admitted.ok()) return WithLastError(admitted.status(), last_error);
      permit = *admitted;
      if (cancelled && cancelled()) {
        // Gone between the grant and the send: the provider never sees it.
        profile.limiter->Release(permit, AttemptResult::kCancelled, -1, clock_->Now(),
                                 /*never_sent=*/true);
        return absl::CancelledError(absl::StrCat("profile '", config.name(),
                                                 "': the caller went away; not sent"));
      }
    }
    accounting_.InFlight(config.name(), sweep, +1);
    const absl::Time started = clock_->Now();
    const absl::Time attempt_deadline = AttemptDeadline(config, started, deadline);
    // The transport's own re-sends are admitted like requests: charged, or not sent.
    int resends_charged = 0;
    std::function<bool()> may_resend;
    if (metered) {
      may_resend = [&profile, &permit, &resends_charged] {
        if (!profile.limiter->ChargeResend(permit)) return false;
        ++resends_charged;
        return true;
      };
    }
    const ProviderCall call{request, params, config, key, attempt_deadline,
                            attempt, stream, cancelled, may_resend};
    AttemptOutcome outcome = profile.provider->Attempt(call);
    if (outcome.ok() && !outcome.reply.usage_reported) {
      ChargeWorstCaseForUnreportedUsage(estimate, config, key, outcome.reply);
    }
    const absl::Duration latency = clock_->Now() - started;
    accounting_.InFlight(config.name(), sweep, -1);
    // A stream cut short was billed for what it sent: the prompt and about a token a chunk.
    const int64_t partial_tokens =
        outcome.streamed_chunks > 0 ? estimate.prompt_tokens + outcome.streamed_chunks : -1;
    if (metered) {
      profile.limiter->Release(
          permit, ResultOf(outcome),
          outcome.ok() ? outcome.reply.prompt_tokens + outcome.reply.completion_tokens
                       : partial_tokens,
          started + outcome.send_delay, outcome.never_sent,
          std::max(0, outcome.requests_sent - 1 - resends_charged));
    }
    if (!outcome.ok() && outcome.streamed_chunks > 0) {
      spent = CostUsd(config, estimate.prompt_tokens, outcome.streamed_chunks);
    }
    if (outcome.ok()) {
      spent = CostUsd(config, outcome.reply.prompt_tokens, outcome.reply.completion_tokens);
      v1::CompleteResponse response =
          ResponseOf(outcome, config, key, attempt, latency, queued, spent);
      accounting_.Succeeded(config.name(), sweep, response.usage(), spent);
      return response;
    }
    if (outcome.failure == FailureKind::kRateLimited) accounting_.RateLimited(config.name(), sweep);
    if (outcome.failure == FailureKind::kServerError) accounting_.ServerError(config.name(), sweep);
    last_error = outcome.status;
    last_hint = outcome.retry_hint;
    if (!outcome.retryable()) return outcome.status;
    if (attempt == max_attempts) break;

    const absl::Duration wait = backoff.Next(attempt - 1, outcome.retry_hint);
    const absl::Time now = clock_->Now();
    if (outcome.failure == FailureKind::kRateLimited && outcome.retry_hint) {
      // The provider's limit is shared by every call of this profile: hold them all.
      profile.limiter->PauseUntil(now + *outcome.retry_hint);
    }
    if (now + wait >= deadline) {
      return RetryPastDeadlineError(config, outcome, wait, deadline - now, attempt, last_error);
    }
    accounting_.Retried(config.name(), sweep);
    LogLine(absl::StrCat("retry profile=", config.name(), " sweep=", sweep, " key=",
                         key.substr(0, 12), " attempt=", attempt, " wait=", Seconds(wait),
                         outcome.retry_hint ? " (provider hint)" : "", " error=",
                         outcome.status.message()));
    if (absl::Status s = BackOff(*clock_, wait, cancelled, config, attempt, last_error); !s.ok()) {
      return s;
    }
  }
  return GaveUpError(config, max_attempts, last_error, last_hint);
}

v1::StatsResponse Gateway::Stats(const v1::StatsRequest& request) {
  v1::StatsResponse response;
  std::set<std::string> seen;
  for (v1::ProfileStats& row : accounting_.Rows(request.sweep_id())) {
    seen.insert(row.profile());
    *response.add_profiles() = std::move(row);
  }
  if (request.sweep_id().empty()) {
    // Configured profiles without traffic still show their limits.
    for (const auto& [name, profile] : profiles_) {
      if (seen.count(name) == 0) response.add_profiles()->set_profile(name);
    }
  }
  for (v1::ProfileStats& row : *response.mutable_profiles()) {
    auto it = profiles_.find(row.profile());
    if (it == profiles_.end()) continue;
    const LimiterSnapshot snap = it->second.limiter->Snapshot();
    row.set_rpm_limit(it->second.config.rpm());
    row.set_tpm_limit(it->second.config.tpm());
    row.set_concurrency_limit(snap.concurrency_limit);
  }
  return response;
}

std::string Gateway::PrometheusMetrics() {
  auto escape = [](const std::string& v) {
    std::string out;
    for (char c : v) {
      if (c == '\\' || c == '"') out += '\\';
      if (c == '\n') {
        out += "\\n";
        continue;
      }
      out += c;
    }
    return out;
  };
  const v1::StatsResponse stats = Stats(v1::StatsRequest());
  std::string out;
  struct Metric {
    const char* name;
    const char* type;
    const char* help;
    double (*value)(const v1::ProfileStats&);
  };
  static const Metric kMetrics[] = {
      {"uavfarm_gateway_calls_total", "counter", "Completed calls (including cache hits).",
       [](const v1::ProfileStats& s) { return static_cast<double>(s.calls()); }},
      {"uavfarm_gateway_cache_hits_total", "counter", "Calls served from the cache.",
       [](const v1::ProfileStats& s) { return static_cast<double>(s.cache_hits()); }},
      {"uavfarm_gateway_prompt_tokens_total", "counter", "Prompt tokens of fresh calls.",
       [](const v1::ProfileStats& s) { return static_cast<double>(s.prompt_tokens()); }},
      {"uavfarm_gateway_completion_tokens_total", "counter", "Completion tokens of fresh calls.",
       [](const v1::ProfileStats& s) { return static_cast<double>(s.completion_tokens()); }},
      {"uavfarm_gateway_reasoning_tokens_total", "counter", "Reasoning tokens of fresh calls.",
       [](const v1::ProfileStats& s) { return static_cast<double>(s.reasoning_tokens()); }},
      {"uavfarm_gateway_cost_usd_total", "counter", "Spend in USD.",
       [](const v1::ProfileStats& s) { return s.cost_usd(); }},
      {"uavfarm_gateway_retries_total", "counter", "Retried attempts.",
       [](const v1::ProfileStats& s) { return static_cast<double>(s.retries()); }},
      {"uavfarm_gateway_rate_limited_total", "counter", "HTTP 429 responses from providers.",
       [](const v1::ProfileStats& s) { return static_cast<double>(s.rate_limited()); }},
      {"uavfarm_gateway_server_errors_total", "counter", "HTTP 5xx responses from providers.",
       [](const v1::ProfileStats& s) { return static_cast<double>(s.server_errors()); }},
      {"uavfarm_gateway_failures_total", "counter", "Calls that failed.",
       [](const v1::ProfileStats& s) { return static_cast<double>(s.failures()); }},
      {"uavfarm_gateway_budget_rejections_total", "counter", "Calls refused by the sweep budget.",
       [](const v1::ProfileStats& s) { return static_cast<double>(s.budget_rejections()); }},
      {"uavfarm_gateway_queue_depth", "gauge", "Calls waiting for the rate limiter.",
       [](const v1::ProfileStats& s) { return static_cast<double>(s.queue_depth()); }},
      {"uavfarm_gateway_in_flight", "gauge", "Calls in flight to the provider.",
       [](const v1::ProfileStats& s) { return static_cast<double>(s.in_flight()); }},
  };
  for (const Metric& m : kMetrics) {
    absl::StrAppend(&out, "# HELP ", m.name, " ", m.help, "\n# TYPE ", m.name, " ", m.type, "\n");
    for (const v1::ProfileStats& s : stats.profiles()) {
      absl::StrAppend(&out, m.name, "{profile=\"", escape(s.profile()), "\",sweep=\"",
                      escape(s.sweep_id()), "\"} ", absl::StrFormat("%.17g", m.value(s)), "\n");
    }
  }
  absl::StrAppend(&out,
                  "# HELP uavfarm_gateway_concurrency_limit Current adaptive concurrency limit.\n"
                  "# TYPE uavfarm_gateway_concurrency_limit gauge\n");
  for (const auto& [name, profile] : profiles_) {
    absl::StrAppend(&out, "uavfarm_gateway_concurrency_limit{profile=\"", escape(name), "\"} ",
                    profile.limiter->Snapshot().concurrency_limit, "\n");
  }
  // Overload counters, per profile, from the limiter.
  struct LimiterMetric {
    const char* name;
    const char* help;
    int64_t (*value)(const LimiterSnapshot&);
  };
  static const LimiterMetric kLimiterMetrics[] = {
      {"uavfarm_gateway_upstream_requests_total",
       "Requests put on the wire to the provider, transport re-sends included.",
       [](const LimiterSnapshot& s) { return s.sent_total; }},
      {"uavfarm_gateway_queue_full_total",
       "Calls refused at once because the limiter's wait queue was full (HTTP 429).",
       [](const LimiterSnapshot& s) { return s.queue_full_total; }},
      {"uavfarm_gateway_cancelled_total",
       "Calls whose caller went away, dropped from the queue or aborted in flight.",
       [](const LimiterSnapshot& s) { return s.cancelled_total; }},
  };
  std::map<std::string, LimiterSnapshot> snapshots;
  for (const auto& [name, profile] : profiles_) snapshots[name] = profile.limiter->Snapshot();
  for (const LimiterMetric& m : kLimiterMetrics) {
    absl::StrAppend(&out, "# HELP ", m.name, " ", m.help, "\n# TYPE ", m.name, " counter\n");
    for (const auto& [name, snap] : snapshots) {
      absl::StrAppend(&out, m.name, "{profile=\"", escape(name), "\"} ", m.value(snap), "\n");
    }
  }
  return out;
}

}  // namespace uavfarm::gateway
