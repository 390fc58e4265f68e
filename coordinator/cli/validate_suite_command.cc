// `uavfarm validate-suite --clgsce DIR [--set basic|advanced] | --suite FILE
// [--noise off|airsim-like]`:
// flies every task's ground truth through the simulator's skills and checks that the scoring
// gives it full marks, so that the simulator cannot be blamed for a generated script's failure.
// Prints one row per task, then how close the flown transitions come to the tolerance (per
// axis: smallest, median and largest margin over every compared action, and how many are
// within 10 % of it); exits 1 when any task fails or the tasks cannot be read, 2 on bad flags.
#include <cstdio>
#include <string>
#include <vector>

#include "absl/flags/declare.h"
#include "absl/flags/flag.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "coordinator/cli/commands.h"
#include "datasets/clgsce.h"
#include "datasets/suite_io.h"
#include "scoring/match.h"
#include "sim_worker/oracle/oracle.h"
#include "uavfarm/v1/sim.pb.h"

ABSL_DECLARE_FLAG(std::string, clgsce);
ABSL_DECLARE_FLAG(std::string, set);
ABSL_DECLARE_FLAG(std::string, suite);
ABSL_FLAG(std::string, noise, "off", "Sensor noise profile for validate-suite: off or airsim-like");
ABSL_FLAG(std::string, vehicle, "", "Vehicle profile for validate-suite (default airsim-quad)");
ABSL_FLAG(uint64_t, noise_seed, 1, "Seed of the sensor noise for validate-suite");
ABSL_FLAG(std::string, scoring_preset, "paper",
          "Scoring preset for validate-suite: paper or published-code");

namespace uavfarm::cli {
namespace {

void PrintTask(const skills::TaskValidation& v) {
  std::string status = v.passed() ? "ok" : "FAIL";
  if (!v.flight.ok()) status = absl::StrCat("FAIL: ", v.flight.message());
  std::printf("%-14s %5d %8d %7d %7.3f %9.3f %8.2f %8.1f  %s\n", v.task_id.c_str(),
              v.match.expected, static_cast<int>(v.detected.size()), v.match.correct,
              v.match.completeness, v.worst_position_error_m, v.worst_yaw_error_deg,
              v.trace.sim_time_s(), status.c_str());
}

void PrintMargin(const char* axis, const skills::MarginStats& m, const char* unit) {
  std::printf("%-9s %7.3f %-3s %9.4f %9.4f %9.4f %11d %8d\n", axis, m.tolerance, unit, m.min,
              m.median, m.max, m.near_edge, m.outside);
}

// The distribution of margins to the tolerance: a suite whose oracle flights pass with margins
// near zero would fail on a slightly different simulator, so the pass alone says little.
void PrintMargins(const skills::SuiteMargins& m) {
  std::printf(
      "\nmargin to the tolerance (tolerance - |flown - truth|) over %d compared actions; "
      "near edge: margin < 10 %% of the tolerance; outside: margin < 0\n",
      m.dx.pairs);
  std::printf("%-9s %11s %9s %9s %9s %11s %8s\n", "axis", "tolerance", "min", "median", "max",
              "near edge", "outside");
  PrintMargin("dx", m.dx, "m");
  PrintMargin("dy", m.dy, "m");
  PrintMargin("dz", m.dz, "m");
  PrintMargin("worst xyz", m.position, "m");
  PrintMargin("dyaw", m.dyaw, "deg");
}

}  // namespace

int RunValidateSuite(const Args& args) {
  if (!args.empty()) {
    std::fprintf(stderr, "uavfarm validate-suite: unexpected argument '%s'\n", args[0].c_str());
    return 2;
  }
  const std::string dir = absl::GetFlag(FLAGS_clgsce);
  const std::string native = absl::GetFlag(FLAGS_suite);
  if (dir.empty() == native.empty()) {
    std::fprintf(stderr,
                 "uavfarm validate-suite: give the tasks: --clgsce DIR [--set S] (the published "
                 "layout) or --suite FILE (a native suite), not both\n");
    return 2;
  }
  absl::StatusOr<scoring::Preset> preset = scoring::FindPreset(absl::GetFlag(FLAGS_scoring_preset));
  if (!preset.ok()) {
    std::fprintf(stderr, "uavfarm validate-suite: %s\n", preset.status().ToString().c_str());
    return 2;
  }
  v1::SimSettings settings;
  settings.set_noise_profile(absl::GetFlag(FLAGS_noise));
  settings.set_vehicle_profile(absl::GetFlag(FLAGS_vehicle));
  settings.set_seed(absl::GetFlag(FLAGS_noise_seed));

  // The suites to fly: the native file, or the published sets.
  std::vector<std::string> sets;
  if (!native.empty()) {
    sets.push_back(native);
  } else if (!absl::GetFlag(FLAGS_set).empty()) {
    sets.push_back(absl::GetFlag(FLAGS_set));
  } else {
    for (absl::string_view s : datasets::kClgsceSets) sets.emplace_back(s);
  }
  int failed = 0, total = 0;
  for (const std::string& set : sets) {
    absl::StatusOr<v1::Suite> suite =
        native.empty() ? datasets::LoadClgsceSuite(dir, set) : datasets::ReadNativeSuite(set);
    if (!suite.ok()) {
      std::fprintf(stderr, "uavfarm validate-suite: %s\n", suite.status().ToString().c_str());
      return 1;
    }
    std::printf("# %s: oracle flights, noise %s, vehicle %s, preset %s\n\n",
                suite->name().c_str(), settings.noise_profile().c_str(),
                settings.vehicle_profile().empty() ? "airsim-quad"
                                                   : settings.vehicle_profile().c_str(),
                preset->name.c_str());
    std::printf("%-14s %5s %8s %7s %7s %9s %8s %8s  %s\n", "task", "truth", "detected",
                "correct", "compl.", "max|dp|m", "max|dyaw|", "sim s", "status");
    const skills::SuiteValidation result = skills::ValidateSuite(*suite, settings, *preset);
    for (const skills::TaskValidation& v : result.tasks) {
      PrintTask(v);
      // A setup error (bad profile name) fails every task the same way: report it once.
      if (!v.flight.ok() && v.flight.code() == absl::StatusCode::kNotFound) {
        std::fprintf(stderr, "uavfarm validate-suite: %s\n", v.flight.ToString().c_str());
        return 2;
      }
    }
    PrintMargins(skills::MarginsOf(result, *preset));
    failed += static_cast<int>(result.tasks.size()) - result.passed;
    total += static_cast<int>(result.tasks.size());
    std::printf("\n%d of %d tasks reach completeness 1.0\n\n", result.passed,
                static_cast<int>(result.tasks.size()));
  }
  if (failed > 0) {
    std::fprintf(stderr, "uavfarm validate-suite: %d of %d tasks failed\n", failed, total);
    return 1;
  }
  return 0;
}

}  // namespace uavfarm::cli
