#include "llm_gateway/accounting.h"

#include <algorithm>

#include "absl/strings/cord.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "llm_gateway/log.h"

namespace uavfarm::gateway {
namespace {

constexpr char kBudgetExhaustedPayload[] = "type.uavfarm.dev/budget_exhausted";

}  // namespace

bool IsBudgetExhausted(const absl::Status& status) {
  return status.code() == absl::StatusCode::kResourceExhausted &&
         status.GetPayload(kBudgetExhaustedPayload).has_value();
}

v1::ProfileStats& Accounting::Row(const std::string& profile, const std::string& sweep) {
  v1::ProfileStats& row = rows_[{profile, sweep}];
  if (row.profile().empty()) {
    row.set_profile(profile);
    row.set_sweep_id(sweep);
  }
  return row;
}

absl::Status Accounting::LoadJournal() {
  if (journal_ == nullptr) return absl::OkStatus();
  absl::StatusOr<std::map<std::string, double>> spend = journal_->LoadSweepSpend();
  if (!spend.ok()) return spend.status();
  absl::MutexLock lock(&mu_);
  for (const auto& [sweep, committed] : *spend) budgets_[sweep].spent = committed;
  return absl::OkStatus();
}

absl::Status Accounting::Journal(const std::string& sweep, const SweepBudget& b) {
  if (journal_ == nullptr) return absl::OkStatus();
  return journal_->RecordSweepSpend(sweep, b.spent + b.reserved);
}

absl::Status Accounting::Reserve(const std::string& profile, const std::string& sweep,
                                 std::optional<double> budget_usd, double estimate_usd) {
  absl::MutexLock lock(&mu_);
  SweepBudget& b = budgets_[sweep];  // Map nodes stay put while the lock is released.
  if (b.budget == 0) b.budget = default_budget_usd_;
  if (budget_usd && *budget_usd > 0) {
    b.budget = b.budget > 0 ? std::min(b.budget, *budget_usd) : *budget_usd;
  }
  v1::ProfileStats& row = Row(profile, sweep);
  row.set_budget_usd(b.budget);
  // A relative epsilon keeps exact fits (estimate == remaining) admissible despite rounding.
  auto fits = [&](double in_flight) {
    return b.budget == 0 || b.spent + in_flight + estimate_usd <= b.budget * (1 + 1e-12);
  };
  // Waiting is bounded: every reservation in flight settles when its call ends (each call has
  // a deadline). Refusing instead would turn away calls that fit once the others are done.
  while (fits(0) && !fits(b.reserved)) settled_.Wait(&mu_);
  if (!fits(0)) {
    row.set_budget_rejections(row.budget_rejections() + 1);
    absl::Status refused = absl::ResourceExhaustedError(absl::StrFormat(
        "budget exhausted: sweep '%s' has spent $%.6f of its $%.6f budget; this call to "
        "profile '%s' may cost up to $%.6f (set max_tokens to lower its worst case)",
        sweep, b.spent, b.budget, profile, estimate_usd));
    refused.SetPayload(kBudgetExhaustedPayload, absl::Cord(absl::StrFormat(
                                                    "%.17g %.17g", b.spent, b.budget)));
    return refused;
  }
  b.reserved += estimate_usd;
  // A free call (the synthetic model, a local server without prices) changes no spend: no
  // write, so unpriced sweeps pay nothing for the record.
  if (estimate_usd <= 0) return absl::OkStatus();
  if (absl::Status s = Journal(sweep, b); !s.ok()) {
    // Fail closed: a reservation that is not on record would not survive a restart.
    b.reserved = std::max(0.0, b.reserved - estimate_usd);
    settled_.SignalAll();
    return absl::UnavailableError(
        absl::StrCat("sweep '", sweep, "': cannot record the budget reservation: ", s.message()));
  }
  return absl::OkStatus();
}

void Accounting::Settle(const std::string& sweep, double estimate_usd, double spent_usd) {
  absl::MutexLock lock(&mu_);
  SweepBudget& b = budgets_[sweep];
  b.reserved = std::max(0.0, b.reserved - estimate_usd);
  b.spent += spent_usd;
  if (estimate_usd <= 0 && spent_usd <= 0) {
    settled_.SignalAll();
    return;
  }
  if (absl::Status s = Journal(sweep, b); !s.ok()) {
    // The record keeps the reservation, which is at least the spend: a restart errs high.
    LogLine(base::LogLevel::kWarning,
            absl::StrCat("sweep '", sweep, "': cannot record the settled spend: ", s.message()));
  }
  settled_.SignalAll();
}

void Accounting::CacheHit(const std::string& profile, const std::string& sweep) {
  absl::MutexLock lock(&mu_);
  v1::ProfileStats& row = Row(profile, sweep);
  row.set_calls(row.calls() + 1);
  row.set_cache_hits(row.cache_hits() + 1);
}

void Accounting::Succeeded(const std::string& profile, const std::string& sweep,
                           const v1::Usage& usage, double cost_usd) {
  absl::MutexLock lock(&mu_);
  v1::ProfileStats& row = Row(profile, sweep);
  row.set_calls(row.calls() + 1);
  row.set_prompt_tokens(row.prompt_tokens() + usage.prompt_tokens());
  row.set_completion_tokens(row.completion_tokens() + usage.completion_tokens());
  row.set_reasoning_tokens(row.reasoning_tokens() + usage.reasoning_tokens());
  row.set_cost_usd(row.cost_usd() + cost_usd);
}

void Accounting::Failed(const std::string& profile, const std::string& sweep) {
  absl::MutexLock lock(&mu_);
  v1::ProfileStats& row = Row(profile, sweep);
  row.set_calls(row.calls() + 1);
  row.set_failures(row.failures() + 1);
}

void Accounting::Retried(const std::string& profile, const std::string& sweep) {
  absl::MutexLock lock(&mu_);
  v1::ProfileStats& row = Row(profile, sweep);
  row.set_retries(row.retries() + 1);
}

void Accounting::RateLimited(const std::string& profile, const std::string& sweep) {
  absl::MutexLock lock(&mu_);
  v1::ProfileStats& row = Row(profile, sweep);
  row.set_rate_limited(row.rate_limited() + 1);
}

void Accounting::ServerError(const std::string& profile, const std::string& sweep) {
  absl::MutexLock lock(&mu_);
  v1::ProfileStats& row = Row(profile, sweep);
  row.set_server_errors(row.server_errors() + 1);
}

void Accounting::Queued(const std::string& profile, const std::string& sweep, int delta) {
  absl::MutexLock lock(&mu_);
  v1::ProfileStats& row = Row(profile, sweep);
  row.set_queue_depth(row.queue_depth() + delta);
}

void Accounting::InFlight(const std::string& profile, const std::string& sweep, int delta) {
  absl::MutexLock lock(&mu_);
  v1::ProfileStats& row = Row(profile, sweep);
  row.set_in_flight(row.in_flight() + delta);
}

std::vector<v1::ProfileStats> Accounting::Rows(const std::string& sweep) {
  absl::MutexLock lock(&mu_);
  std::vector<v1::ProfileStats> out;
  for (const auto& [key, row] : rows_) {
    if (sweep.empty() || key.second == sweep) {
      out.push_back(row);
      auto b = budgets_.find(key.second);
      if (b != budgets_.end()) out.back().set_budget_usd(b->second.budget);
    }
  }
  return out;
}

}  // namespace uavfarm::gateway
