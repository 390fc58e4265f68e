#include "coordinator/report_page.h"

#include <filesystem>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/time/time.h"
#include "coordinator/svg_png.h"
#include "google/protobuf/text_format.h"

namespace uavfarm::coordinator {
namespace {

namespace fs = std::filesystem;

bool Exists(const std::string& run_dir, const std::string& relative) {
  std::error_code ec;
  return fs::is_regular_file(fs::path(run_dir) / relative, ec);
}

// Markdown link text: brackets would end the link early.
std::string LinkText(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '[' || c == ']' || c == '\\') out.push_back('\\');
    out.push_back(c);
  }
  return out;
}

std::string Elapsed(double seconds) {
  const int64_t s = static_cast<int64_t>(std::llround(seconds));
  if (s < 60) return absl::StrCat(s, " s");
  if (s < 3600) return absl::StrFormat("%d min %02d s", s / 60, s % 60);
  return absl::StrFormat("%d h %02d min", s / 3600, (s % 3600) / 60);
}

}  // namespace

std::string FormatUtc(absl::Time t) {
  const absl::Time micros = absl::FromUnixMicros(
      static_cast<int64_t>(std::llround(absl::ToDoubleMicroseconds(t - absl::UnixEpoch()))));
  return absl::FormatTime("%Y-%m-%d %H:%M:%S UTC", micros, absl::UTCTimeZone());
}

std::string RenderReportPage(const Report& report, const ReportPageInfo& info,
                             const std::string& run_dir) {
  const std::string models = report.models.empty() ? "none recorded"
                                                   : absl::StrJoin(report.models, ", ");
  const std::string spec_file = "report/spec.textproto";
  std::string out;
  // The first line carries the provenance: a synthetic run must never be mistaken for a model.
  absl::StrAppend(&out, "# ", info.spec.name(), ": ",
                  report.synthetic ? absl::StrCat("SYNTHETIC LLM (", models, ")")
                                   : absl::StrCat("LLM ", models),
                  ", spec ", info.spec.name(), ", seed ", info.spec.seed(), "\n\n");
  if (report.synthetic) {
    absl::StrAppend(&out, "> These numbers come from the synthetic error model of an LLM, a test "
                          "and planning instrument; they are not evidence about any language "
                          "model.\n\n");
  }
  absl::StrAppend(&out, "- Sweep: `", info.sweep_id, "`; spec `", info.spec.name(), "`",
                  Exists(run_dir, spec_file) ? absl::StrCat(" ([", spec_file, "](", spec_file, "))")
                                             : "",
                  "; seed ", info.spec.seed(), "\n");
  absl::StrAppend(&out, "- Models: ", report.synthetic ? absl::StrCat("synthetic LLM: ", models)
                                                       : models,
                  "\n");
  if (!report.prompts.empty()) absl::StrAppend(&out, "- ", report.prompts, "\n");
  if (info.submitted_at > absl::UnixEpoch()) {
    absl::StrAppend(&out, "- Dates (journal, UTC): submitted ", FormatUtc(info.submitted_at));
    if (info.finished_at >= info.submitted_at && info.finished_at > absl::UnixEpoch()) {
      absl::StrAppend(&out, ", finished ", FormatUtc(info.finished_at), " (",
                      Elapsed(absl::ToDoubleSeconds(info.finished_at - info.submitted_at)), ")");
    }
    absl::StrAppend(&out, "\n");
  }
  absl::StrAppend(&out, "- Totals: ", report.episodes, " episodes (", report.failed_episodes,
                  " failed on every attempt), ", report.llm_calls, " LLM calls, ", report.tokens,
                  " tokens, $", absl::StrFormat("%.4f", report.cost_usd),
                  report.truncated_replies > 0
                      ? absl::StrCat("; ", report.truncated_replies,
                                     " replies cut off at the token limit")
                      : "",
                  "\n");
  const std::string dir = info.run_dir_display.empty() ? run_dir : info.run_dir_display;
  absl::StrAppend(&out, "- Reproduce: `uavfarm submit ", dir, "/", spec_file,
                  "` against a coordinator and gateway with the same profiles; with a "
                  "replaying gateway the results are byte-identical.\n");
  for (const std::string& w : info.warnings) absl::StrAppend(&out, "- Note: ", w, "\n");

  absl::StrAppend(&out, "\n## Tables\n\n");
  std::vector<std::string> all;
  for (const char* f : {"report/tables.md", "report/tables.json", "report/tables.tex"}) {
    if (Exists(run_dir, f)) all.push_back(absl::StrCat("[", fs::path(f).filename().string(), "](", f, ")"));
  }
  if (!all.empty()) absl::StrAppend(&out, "Every table in one file: ", absl::StrJoin(all, ", "), ".\n\n");
  int listed = 0;
  for (const scoring::Table& t : report.tables) {
    const std::string csv = absl::StrCat("report/", t.label, ".csv");
    if (!Exists(run_dir, csv)) continue;
    absl::StrAppend(&out, "- [", LinkText(t.title), "](", csv, ")\n");
    ++listed;
  }
  if (listed == 0) absl::StrAppend(&out, "No table files.\n");

  absl::StrAppend(&out, "\n## Figures\n");
  listed = 0;
  for (const Figure& f : report.figures) {
    const std::string svg = absl::StrCat("report/", f.label, ".svg");
    const std::string png = absl::StrCat("report/", f.label, ".png");
    const std::string pdf = absl::StrCat("report/", f.label, ".pdf");
    if (!Exists(run_dir, svg)) continue;
    absl::StrAppend(&out, "\n### ", f.title, "\n\n![", LinkText(f.title), "](", svg, ")\n\n[SVG](",
                    svg, ")", Exists(run_dir, png) ? absl::StrCat(" · [PNG](", png, ")") : "",
                    Exists(run_dir, pdf) ? absl::StrCat(" · [PDF](", pdf, ")") : "", "\n");
    ++listed;
  }
  if (listed == 0) absl::StrAppend(&out, "\nNo figure files.\n");
  return out;
}

absl::Status WriteReportArtifacts(const Report& report, const ReportPageInfo& info,
                                  const std::string& run_dir, const ArtifactOptions& options) {
  // The report directory is built whole beside the live one and swapped in, so no file of an
  // earlier report (a table or figure this one lacks, a PNG this render failed, another
  // spec's report) survives into it. Either directory may be left by a crash: neither is
  // ever read, and both are cleared here.
  const fs::path run(run_dir);
  const fs::path staging = run / ".report-new";
  const fs::path retired = run / ".report-old";
  auto io_error = [](const fs::path& p, const std::error_code& ec) {
    return absl::PermissionDeniedError(absl::StrCat(p.string(), ": ", ec.message()));
  };
  std::error_code ec;
  for (const fs::path& p : {staging, retired}) {
    fs::remove_all(p, ec);
    if (ec) return io_error(p, ec);
  }
  const std::string dir = (staging / "report").string();
  if (absl::Status s = WriteReportFiles(report, dir); !s.ok()) return s;
  std::string spec_text;
  google::protobuf::TextFormat::Printer printer;
  if (!printer.PrintToString(info.spec, &spec_text)) {
    return absl::InternalError("cannot print the sweep spec as text");
  }
  if (absl::Status s = WriteFileAtomically(dir + "/spec.textproto", spec_text); !s.ok()) return s;
  std::vector<std::pair<absl::string_view, std::string>> pngs;
  for (const Figure& f : report.figures) {
    const std::string svg = absl::StrCat(dir, "/", f.label, ".svg");
    if (absl::Status s = WriteFileAtomically(svg, f.svg); !s.ok()) return s;
    // The copies are a convenience: when rendering fails the page links the SVG alone.
    pngs.emplace_back(f.svg, absl::StrCat(dir, "/", f.label));
  }
  if (options.png) (void)RenderFigureCopies(pngs);
  ReportPageInfo page_info = info;
  if (page_info.run_dir_display.empty()) page_info.run_dir_display = run_dir;
  const std::string page = RenderReportPage(report, page_info, staging.string());

  // The page goes first and comes back last: a crash in between leaves no page (the
  // coordinator writes the report again on restart), never a page linking another report.
  const fs::path live = run / "report";
  fs::remove(run / "report.md", ec);
  if (ec) return io_error(run / "report.md", ec);
  if (fs::exists(live, ec)) {
    fs::rename(live, retired, ec);
    if (ec) return io_error(live, ec);
  }
  fs::rename(staging / "report", live, ec);
  if (ec) return io_error(live, ec);
  if (absl::Status s = WriteFileAtomically((run / "report.md").string(), page); !s.ok()) return s;
  for (const fs::path& p : {staging, retired}) fs::remove_all(p, ec);
  return absl::OkStatus();
}

}  // namespace uavfarm::coordinator
