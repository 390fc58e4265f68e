// Accounting: per (profile, sweep) counters for Stats and /metrics, and per-sweep budgets.
//
// Contract: budgets are hard caps. Reserve() admits a call only if its worst-case cost fits
// beside what the sweep has spent and the worst cases of its calls still in flight, so
// concurrency cannot overshoot; a call that would fit once the calls in flight settle waits
// for them, and one that cannot fit even then is refused with RESOURCE_EXHAUSTED, a message
// starting "budget exhausted" with the spent and allowed amounts, and the payload that
// IsBudgetExhausted() recognises. A sweep's budget is the smallest positive cap any of its
// requests carried (or the gateway default). Cache hits spend nothing.
//
// With a journal, every reservation and settlement is recorded before Reserve()/Settle()
// return as the sweep's committed spend (spent + reserved), and LoadJournal() starts from it:
// a restarted gateway counts calls that were in flight at a crash at their worst case.
// Thread-safe.
#ifndef UAVFARM_LLM_GATEWAY_ACCOUNTING_H_
#define UAVFARM_LLM_GATEWAY_ACCOUNTING_H_

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/status/status.h"
#include "absl/synchronization/mutex.h"
#include "llm_gateway/cache.h"
#include "uavfarm/v1/llm.pb.h"

namespace uavfarm::gateway {

// Whether `status` is a budget refusal from Accounting::Reserve (not retryable: the sweep's
// budget does not grow by waiting).
bool IsBudgetExhausted(const absl::Status& status);

class Accounting {
 public:
  // `journal` (may be null: spend in memory only) must outlive the Accounting.
  explicit Accounting(double default_budget_usd, ResponseCache* journal = nullptr)
      : default_budget_usd_(default_budget_usd), journal_(journal) {}

  // Starts every sweep recorded in the journal from its committed spend. Call once, first.
  absl::Status LoadJournal();

  // Budgets. `budget_usd` is the request's cap (nullopt or 0 = none given); `estimate_usd`
  // the call's worst-case cost. May wait for calls in flight of the same sweep to settle.
  absl::Status Reserve(const std::string& profile, const std::string& sweep,
                       std::optional<double> budget_usd, double estimate_usd);
  // Ends a reservation: `spent_usd` is the actual cost (0 when the call failed).
  void Settle(const std::string& sweep, double estimate_usd, double spent_usd);

  // Counters.
  void CacheHit(const std::string& profile, const std::string& sweep);
  void Succeeded(const std::string& profile, const std::string& sweep, const v1::Usage& usage,
                 double cost_usd);
  void Failed(const std::string& profile, const std::string& sweep);
  void Retried(const std::string& profile, const std::string& sweep);
  void RateLimited(const std::string& profile, const std::string& sweep);
  void ServerError(const std::string& profile, const std::string& sweep);
  // Queue and in-flight gauges (+1 / -1).
  void Queued(const std::string& profile, const std::string& sweep, int delta);
  void InFlight(const std::string& profile, const std::string& sweep, int delta);

  // Rows for every (profile, sweep) seen, restricted to `sweep` when non-empty; limit fields
  // are left for the caller to fill.
  std::vector<v1::ProfileStats> Rows(const std::string& sweep);

 private:
  struct SweepBudget {
    double budget = 0;  // 0 = none.
    double spent = 0;
    double reserved = 0;
  };
  v1::ProfileStats& Row(const std::string& profile, const std::string& sweep)
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  absl::Status Journal(const std::string& sweep, const SweepBudget& b)
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);

  const double default_budget_usd_;
  ResponseCache* const journal_;
  absl::Mutex mu_;
  absl::CondVar settled_;  // Signalled whenever a reservation ends.
  std::map<std::pair<std::string, std::string>, v1::ProfileStats> rows_ ABSL_GUARDED_BY(mu_);
  std::map<std::string, SweepBudget> budgets_ ABSL_GUARDED_BY(mu_);
};

}  // namespace uavfarm::gateway

#endif  // UAVFARM_LLM_GATEWAY_ACCOUNTING_H_
