// The report's failure analysis at the headline cell, per suite whose tasks carry complexity
// labels: the mean completeness of failed episodes per method and complexity (the paper's
// Table V) and the failed repetitions per task and method (its failure-count figure as a table).
//
// Internal to the report (report.h is the contract).
#ifndef UAVFARM_COORDINATOR_REPORT_FAILURES_H_
#define UAVFARM_COORDINATOR_REPORT_FAILURES_H_

#include <vector>

#include "absl/status/statusor.h"
#include "coordinator/report_cells.h"
#include "scoring/table.h"

namespace uavfarm::coordinator::report_internal {

// "failed-complexity-<suite>" then "failures-per-task-<suite>", for each labelled suite.
absl::StatusOr<std::vector<scoring::Table>> FailureTables(const ReportCells& cells);

}  // namespace uavfarm::coordinator::report_internal

#endif  // UAVFARM_COORDINATOR_REPORT_FAILURES_H_
