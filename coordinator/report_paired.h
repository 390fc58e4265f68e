// The report's paired comparisons: Δ = A − B over the (task, repetition) slots both sides
// completed, with a paired bootstrap interval (tasks resampled), a task-clustered standard error
// and McNemar's exact test on success, one row per pair that shares slots.
//
// Internal to the report (report.h is the contract). Bootstrap seeds derive from the sweep seed
// and the compared cells, so the tables are deterministic.
#ifndef UAVFARM_COORDINATOR_REPORT_PAIRED_H_
#define UAVFARM_COORDINATOR_REPORT_PAIRED_H_

#include <vector>

#include "absl/status/statusor.h"
#include "coordinator/report_cells.h"
#include "scoring/table.h"

namespace uavfarm::coordinator::report_internal {

// Per suite: every pair of methods on its headline cell; per method and suite: every pair of
// its evaluator configurations, and every iteration cap against the headline cap.
absl::StatusOr<std::vector<scoring::Table>> PairedTables(const ReportCells& cells);

// Per suite: each scoring variant (a method that differs from another only in a scoring
// override, e.g. one published-code behaviour turned on) against its base, on the headline cell.
absl::StatusOr<std::vector<scoring::Table>> ScoringVariantTables(const ReportCells& cells);

}  // namespace uavfarm::coordinator::report_internal

#endif  // UAVFARM_COORDINATOR_REPORT_PAIRED_H_
