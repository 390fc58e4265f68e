// The report's figures of a sweep (SVG, scoring/svg.h), from the same cells and bootstrap seeds
// as its tables so the two always agree: per suite, SR and completeness vs iteration cap with
// interval bands, LLM time and price per task vs cap (no price figure for a run that cost
// nothing), and for suites with complexity labels the failed repetitions per task by method and
// the mean completeness of failed episodes per method and complexity. A synthetic run's figures
// carry kSyntheticFigureBanner and label LLM time modelled.
//
// Internal to the report (report.h is the contract).
#ifndef UAVFARM_COORDINATOR_REPORT_FIGURES_H_
#define UAVFARM_COORDINATOR_REPORT_FIGURES_H_

#include <vector>

#include "absl/status/statusor.h"
#include "coordinator/report.h"
#include "coordinator/report_cells.h"

namespace uavfarm::coordinator::report_internal {

// The cap figures of every suite, then the failure figures of every suite.
absl::StatusOr<std::vector<Figure>> ReportFigures(const ReportCells& cells);

}  // namespace uavfarm::coordinator::report_internal

#endif  // UAVFARM_COORDINATOR_REPORT_FIGURES_H_
