#include "coordinator/finisher.h"

#include <filesystem>

#include "absl/strings/str_cat.h"
#include "base/file.h"
#include "coordinator/report.h"

namespace uavfarm::coordinator {

absl::StatusOr<Report> WriteSweepReport(Journal* journal, const SweepRow& row,
                                        const std::vector<v1::EpisodeResult>& results,
                                        const std::string& run_dir,
                                        const ArtifactOptions& artifacts) {
  absl::StatusOr<std::vector<v1::EpisodeSpec>> episodes = journal->Episodes(row.sweep_id);
  if (!episodes.ok()) return episodes.status();
  ReportPageInfo info;
  info.sweep_id = row.sweep_id;
  info.spec = row.spec;
  info.submitted_at = row.submitted_at;
  info.finished_at = row.finished_at;
  info.run_dir_display = run_dir;
  // The evaluation-accuracy experiment runs outside the sweep; its JSON beside the run joins
  // the report. A broken file is reported on the page instead of failing the sweep's report.
  ReportExtras extras;
  EvalAccuracyData eval;
  const std::string eval_path = run_dir.empty() ? "" : run_dir + "/eval-accuracy.json";
  std::error_code ec;
  if (!eval_path.empty() && std::filesystem::is_regular_file(eval_path, ec)) {
    absl::StatusOr<std::string> text = base::ReadFile(eval_path);
    absl::StatusOr<EvalAccuracyData> parsed =
        text.ok() ? ParseEvalAccuracyJson(*text, "eval-accuracy.json")
                  : absl::StatusOr<EvalAccuracyData>(text.status());
    if (parsed.ok()) {
      eval = *std::move(parsed);
      extras.eval_accuracy = &eval;
    } else {
      info.warnings.push_back(absl::StrCat("evaluation accuracy left out: ",
                                           parsed.status().message()));
    }
  }
  absl::StatusOr<Report> report = BuildReport(row.spec, row.sweep_id, *episodes, results, extras);
  if (!report.ok()) return report.status();
  if (!run_dir.empty()) {
    if (absl::Status s = WriteReportArtifacts(*report, info, run_dir, artifacts); !s.ok()) {
      return s;
    }
  }
  return report;
}

Finisher MakeReportFinisher(std::string run_root, ArtifactOptions artifacts) {
  return [run_root, artifacts](Journal* journal, const SweepRow& row,
                               const std::vector<v1::EpisodeResult>& results) -> absl::Status {
    const std::string run_dir =
        run_root.empty() ? "" : absl::StrCat(run_root, "/", row.spec.name());
    absl::StatusOr<Report> report = WriteSweepReport(journal, row, results, run_dir, artifacts);
    if (!report.ok()) return report.status();
    // "md" last: its presence marks the report complete (MaybeFinish checks it).
    for (const char* format : {"csv", "json", "latex", "md"}) {
      absl::StatusOr<std::string> text = RenderReport(*report, format);
      if (!text.ok()) return text.status();
      if (format == std::string("md")) {
        if (absl::Status s = journal->PutReport(row.sweep_id, "synthetic",
                                                report->synthetic ? "1" : "0");
            !s.ok()) {
          return s;
        }
      }
      if (absl::Status s = journal->PutReport(row.sweep_id, format, *text); !s.ok()) return s;
    }
    return absl::OkStatus();
  };
}

}  // namespace uavfarm::coordinator
