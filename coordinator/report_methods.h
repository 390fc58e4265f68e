// The report's tables per method at the headline cell: SR and completeness per method and
// suite with their intervals (the paper's Table III), and per suite the per-task spread of
// completeness per method (Table IV).
//
// Internal to the report (report.h is the contract).
#ifndef UAVFARM_COORDINATOR_REPORT_METHODS_H_
#define UAVFARM_COORDINATOR_REPORT_METHODS_H_

#include <vector>

#include "absl/status/statusor.h"
#include "coordinator/report_cells.h"
#include "scoring/table.h"

namespace uavfarm::coordinator::report_internal {

// The "methods" table: one row per method, SR (Wilson) and completeness (bootstrap) per suite.
// Its bootstrap seeds are the caps tables', so both print the same interval for a cell.
absl::StatusOr<scoring::Table> MethodSummaryTable(const ReportCells& cells);

// One "spread-<suite>" table per suite where some task has two or more repetitions and the
// methods ran the same tasks.
absl::StatusOr<std::vector<scoring::Table>> TaskSpreadTables(const ReportCells& cells);

}  // namespace uavfarm::coordinator::report_internal

#endif  // UAVFARM_COORDINATOR_REPORT_METHODS_H_
