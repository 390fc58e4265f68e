// The report page of a finished sweep, runs/NAME/report.md, and every file it links.
//
// WriteReportArtifacts writes, under a run directory:
//   report/tables.{md,json,tex} and one CSV per table (WriteReportFiles),
//   report/<figure>.svg for every figure, and report/<figure>.png beside it (unless
//   ArtifactOptions::png is off, or that figure fails to render: the page then links the SVG),
//   report/spec.textproto, the sweep spec as journalled (what the reproduce command submits),
//   report.md, the page: its first line names the run, the LLM (or "SYNTHETIC LLM"), the spec
//   and the seed; then dates from the journal (never the clock), totals of calls, tokens and
//   cost, the command that reproduces the sweep, and links to every table and figure file —
//   only files that exist on disk when the page is written.
// Deterministic: the same report and page info give byte-identical files.
#ifndef UAVFARM_COORDINATOR_REPORT_PAGE_H_
#define UAVFARM_COORDINATOR_REPORT_PAGE_H_

#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "coordinator/report.h"
#include "uavfarm/v1/farm.pb.h"

namespace uavfarm::coordinator {

// What the page says about the sweep besides its results.
struct ReportPageInfo {
  std::string sweep_id;
  v1::SweepSpec spec;
  absl::Time submitted_at = absl::UnixEpoch();  // From the journal; UnixEpoch() = unknown.
  absl::Time finished_at = absl::UnixEpoch();
  // How the page refers to the run directory in the reproduce command, e.g. "runs/rep".
  std::string run_dir_display;
  std::vector<std::string> warnings;  // e.g. an unreadable eval-accuracy file.
};

struct ArtifactOptions {
  bool png = true;  // Also write report/<figure>.png (coordinator/svg_png.h).
};

// The page for `report`, linking only those of its files that exist under `run_dir`.
std::string RenderReportPage(const Report& report, const ReportPageInfo& info,
                             const std::string& run_dir);

// Writes the tables, figures, spec copy and the page (last) into `run_dir`. report/ is
// written afresh: it holds this report's files and nothing of an earlier one. It is built
// beside the live directory and renamed into place; report.md is removed before the swap and
// written after it, so a crash never leaves a page linking files of another report.
absl::Status WriteReportArtifacts(const Report& report, const ReportPageInfo& info,
                                  const std::string& run_dir,
                                  const ArtifactOptions& options = {});

// "2025-03-04 05:06:07 UTC" for a journal time (rounded to the microsecond, then truncated to
// the second).
std::string FormatUtc(absl::Time t);

}  // namespace uavfarm::coordinator

#endif  // UAVFARM_COORDINATOR_REPORT_PAGE_H_
