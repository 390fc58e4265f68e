// The report's tables along the sweep's two other axes at the headline cap and cell: SR and
// completeness per evaluator configuration of a method, and SR / completeness / LLM time /
// price / tokens per iteration cap of a (method, configuration, suite).
//
// Internal to the report (report.h is the contract).
#ifndef UAVFARM_COORDINATOR_REPORT_CAPS_H_
#define UAVFARM_COORDINATOR_REPORT_CAPS_H_

#include <vector>

#include "absl/status/statusor.h"
#include "coordinator/report_cells.h"
#include "scoring/table.h"

namespace uavfarm::coordinator::report_internal {

// One "configs-<method>" table per method that ran two or more evaluator configurations.
absl::StatusOr<std::vector<scoring::Table>> ConfigurationTables(const ReportCells& cells);

// One "caps-..." table per (method, configuration, suite) that ran two or more caps; a
// synthetic run's time columns and notes say the LLM time is modelled.
absl::StatusOr<std::vector<scoring::Table>> CapTables(const ReportCells& cells);

}  // namespace uavfarm::coordinator::report_internal

#endif  // UAVFARM_COORDINATOR_REPORT_CAPS_H_
