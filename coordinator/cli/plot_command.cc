// `uavfarm plot RUN --episode ID [--iteration K] [--out FILE]`: the flight-path figure of one
// episode from a run's journal. `uavfarm plot RUN` without --episode rebuilds the run's report
// (tables, figures, report.md) from the journal, e.g. after adding eval-accuracy.json.
//
// RUN is a run directory (runs/NAME, holding journal.db, or beside the coordinator's default
// runs/coordinator.db) or a journal file; --journal names the journal explicitly. Exit 0 on
// success, 1 when the episode or sweep is not found or cannot be drawn, 2 on bad usage.
#include <cstdio>
#include <filesystem>
#include <string>

#include "absl/flags/declare.h"
#include "absl/flags/flag.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "coordinator/cli/commands.h"
#include "coordinator/episode_plot.h"
#include "coordinator/finisher.h"
#include "coordinator/journal.h"
#include "coordinator/report.h"
#include "coordinator/report_page.h"
#include "coordinator/svg_png.h"

ABSL_FLAG(std::string, episode, "", "plot: the episode id to draw");
ABSL_FLAG(int, iteration, -1,
          "plot: iteration to draw (-1 = the result's iteration at the largest cap)");
ABSL_FLAG(std::string, journal, "",
          "plot: the journal file (default: RUN/journal.db, else RUN/../coordinator.db)");
ABSL_DECLARE_FLAG(std::string, out);

namespace uavfarm::cli {
namespace {

namespace fs = std::filesystem;

int Fail(int code, const std::string& message) {
  std::fprintf(stderr, "uavfarm plot: %s\n", message.c_str());
  return code;
}

// The journal for RUN: the flag, RUN itself when it is a file, RUN/journal.db, or the
// coordinator's default journal one level up.
std::string FindJournal(const std::string& run) {
  if (!absl::GetFlag(FLAGS_journal).empty()) return absl::GetFlag(FLAGS_journal);
  std::error_code ec;
  if (fs::is_regular_file(run, ec)) return run;
  for (const fs::path& candidate :
       {fs::path(run) / "journal.db", fs::path(run).lexically_normal().parent_path() /
                                          "coordinator.db"}) {
    if (fs::is_regular_file(candidate, ec)) return candidate.string();
  }
  return "";
}

}  // namespace

int RunPlot(const Args& args) {
  if (args.size() != 1) {
    return Fail(2, "usage: uavfarm plot RUN [--episode ID] [--iteration K] [--out FILE]");
  }
  const std::string run = args[0];
  const std::string journal_path = FindJournal(run);
  if (journal_path.empty()) {
    return Fail(1, absl::StrCat(run, ": no journal (looked for ", run, "/journal.db and ", run,
                                "/../coordinator.db; --journal names one)"));
  }
  std::error_code ec;
  if (!fs::is_regular_file(journal_path, ec)) {
    return Fail(1, absl::StrCat(journal_path, ": no such journal file"));
  }
  absl::StatusOr<std::unique_ptr<coordinator::Journal>> journal =
      coordinator::Journal::Open(journal_path);
  if (!journal.ok()) return Fail(1, std::string(journal.status().message()));
  absl::StatusOr<std::vector<coordinator::SweepRow>> sweeps = (*journal)->ListSweeps();
  if (!sweeps.ok()) return Fail(1, std::string(sweeps.status().message()));
  // Prefer the sweeps named like the run directory; a journal file alone means all of them.
  const std::string name = fs::is_directory(run, ec)
                               ? fs::path(run).lexically_normal().filename().string()
                               : "";
  std::vector<const coordinator::SweepRow*> candidates;
  for (const auto& row : *sweeps) {
    if (name.empty() || row.spec.name() == name) candidates.push_back(&row);
  }
  if (candidates.empty()) {
    for (const auto& row : *sweeps) candidates.push_back(&row);
  }
  if (candidates.empty()) return Fail(1, absl::StrCat(journal_path, ": no sweeps"));

  const std::string episode_id = absl::GetFlag(FLAGS_episode);
  if (episode_id.empty()) {
    // Rebuild the report of the newest matching sweep.
    const coordinator::SweepRow& row = *candidates.back();
    absl::StatusOr<std::vector<v1::EpisodeResult>> results = (*journal)->Results(row.sweep_id);
    if (!results.ok()) return Fail(1, std::string(results.status().message()));
    const std::string run_dir = fs::is_directory(run, ec) ? run : fs::path(run).parent_path().string();
    absl::StatusOr<coordinator::Report> report =
        coordinator::WriteSweepReport(journal->get(), row, *results, run_dir);
    if (!report.ok()) return Fail(1, std::string(report.status().message()));
    std::printf("%s/report.md\n", run_dir.c_str());
    return 0;
  }

  std::vector<std::string> some_ids;
  for (const coordinator::SweepRow* row : candidates) {
    absl::StatusOr<std::vector<v1::EpisodeSpec>> episodes = (*journal)->Episodes(row->sweep_id);
    if (!episodes.ok()) return Fail(1, std::string(episodes.status().message()));
    const v1::EpisodeSpec* spec = nullptr;
    for (const v1::EpisodeSpec& e : *episodes) {
      if (e.episode_id() == episode_id) spec = &e;
      if (some_ids.size() < 3) some_ids.push_back(e.episode_id());
    }
    if (spec == nullptr) continue;
    absl::StatusOr<std::vector<v1::EpisodeResult>> results = (*journal)->Results(row->sweep_id);
    if (!results.ok()) return Fail(1, std::string(results.status().message()));
    const v1::EpisodeResult* result = nullptr;
    for (const v1::EpisodeResult& r : *results) {
      if (r.episode_id() == episode_id) result = &r;
    }
    if (result == nullptr) {
      return Fail(1, absl::StrCat("episode ", episode_id, " has no result yet"));
    }
    absl::StatusOr<scoring::FlightPathPlot> plot =
        coordinator::EpisodeFlightPlot(*spec, *result, absl::GetFlag(FLAGS_iteration));
    if (!plot.ok()) return Fail(1, std::string(plot.status().message()));
    absl::StatusOr<std::string> svg = scoring::RenderFlightPaths(*plot);
    if (!svg.ok()) return Fail(1, std::string(svg.status().message()));
    std::string out = absl::GetFlag(FLAGS_out);
    if (out.empty()) {
      const fs::path dir = fs::is_directory(run, ec) ? fs::path(run) : fs::path(run).parent_path();
      std::string stem = episode_id;
      for (char& c : stem) {
        if (c == '/' || c == '\\' || c == ' ') c = '_';
      }
      out = (dir / "plots" / absl::StrCat(stem, ".svg")).string();
    }
    if (fs::path(out).has_parent_path()) fs::create_directories(fs::path(out).parent_path(), ec);
    if (absl::Status s = coordinator::WriteFileAtomically(out, *svg); !s.ok()) {
      return Fail(1, std::string(s.message()));
    }
    std::printf("%s\n", out.c_str());
    if (fs::path(out).extension() == ".svg") {
      const std::string png = fs::path(out).replace_extension(".png").string();
      if (absl::Status s = coordinator::RenderSvgToPng(*svg, png); s.ok()) {
        std::printf("%s\n", png.c_str());
      } else {
        std::fprintf(stderr, "uavfarm plot: no PNG: %s\n", std::string(s.message()).c_str());
      }
    }
    return 0;
  }
  return Fail(1, absl::StrCat("no episode '", episode_id, "' in ", journal_path,
                              some_ids.empty() ? ""
                                               : absl::StrCat(" (ids look like: ",
                                                              absl::StrJoin(some_ids, ", "), ")")));
}

}  // namespace uavfarm::cli
