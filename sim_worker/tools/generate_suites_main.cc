// uavfarm-generate-suites: writes the shipped procedural suites (datasets/suites/*.textproto)
// from their recipes, after flying every task's ground truth through the simulator (the oracle)
// under each noise profile and checking it scores full completeness.
//
//   uavfarm-generate-suites --root REPO            regenerate and validate both suites
//   uavfarm-generate-suites --root REPO --check    fail (exit 1) if a file differs
//   --suite NAME limits to one suite; --validate=false skips the flights.
// Exit codes: 0 ok, 1 a task failed validation or a file differs, 2 bad flags or I/O error.
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "base/file.h"
#include "base/log.h"
#include "datasets/generator/generator.h"
#include "datasets/suite_io.h"
#include "scoring/match.h"
#include "sim_worker/oracle/oracle.h"

ABSL_FLAG(std::string, root, ".", "Repository root the suite files live under");
ABSL_FLAG(std::string, suite, "", "Only this shipped suite (default: all)");
ABSL_FLAG(bool, check, false, "Compare with the files instead of writing them");
ABSL_FLAG(bool, validate, true, "Fly every task's ground truth in the simulator first");
ABSL_FLAG(std::string, noise, "off,airsim-like", "Noise profiles to validate under");
ABSL_FLAG(uint64_t, noise_seed, 2024, "Sensor-noise seed of the validation flights");

namespace {

using uavfarm::v1::Suite;
namespace gen = uavfarm::datasets::gen;
namespace skills = uavfarm::skills;

// Flies every task; prints failures; returns how many failed.
int Validate(const Suite& suite) {
  const uavfarm::scoring::Preset preset = uavfarm::scoring::FindPreset("paper").value();
  int failed = 0;
  for (absl::string_view noise : absl::StrSplit(absl::GetFlag(FLAGS_noise), ',')) {
    uavfarm::v1::SimSettings settings;
    settings.set_noise_profile(std::string(noise));
    settings.set_seed(absl::GetFlag(FLAGS_noise_seed));
    const auto start = std::chrono::steady_clock::now();
    const skills::SuiteValidation result = skills::ValidateSuite(suite, settings, preset);
    for (const skills::TaskValidation& v : result.tasks) {
      if (v.passed()) continue;
      ++failed;
      uavfarm::base::LogWarning(
          "generate-suites", "oracle flight fails",
          {{"task", v.task_id},
           {"noise", noise},
           {"flight", v.flight.ok() ? std::string("flew") : std::string(v.flight.message())},
           {"completeness", v.match.completeness},
           {"detected", static_cast<int>(v.detected.size())},
           {"expected", v.match.expected}});
    }
    const double secs =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf("%s: %d/%d tasks pass the oracle flight (noise %s, %.1f s)\n",
                suite.name().c_str(), result.passed, static_cast<int>(result.tasks.size()),
                std::string(noise).c_str(), secs);
  }
  return failed;
}

}  // namespace

int main(int argc, char** argv) {
  absl::ParseCommandLine(argc, argv);
  uavfarm::base::InitLogFromFlags();
  const std::string root = absl::GetFlag(FLAGS_root);
  int status = 0;
  for (const gen::SuiteRecipe& recipe : gen::ShippedRecipes()) {
    if (!absl::GetFlag(FLAGS_suite).empty() && recipe.name != absl::GetFlag(FLAGS_suite)) continue;
    absl::StatusOr<Suite> suite = gen::GenerateSuite(recipe);
    if (!suite.ok()) {
      std::fprintf(stderr, "uavfarm-generate-suites: %s\n", suite.status().ToString().c_str());
      return 2;
    }
    if (absl::GetFlag(FLAGS_validate) && Validate(*suite) > 0) {
      std::fprintf(stderr, "uavfarm-generate-suites: %s has tasks that fail their oracle flight; "
                   "nothing written\n", recipe.name.c_str());
      return 1;
    }
    const std::string path = absl::StrCat(root, "/", gen::ShippedSuitePath(recipe.name));
    if (absl::GetFlag(FLAGS_check)) {
      const std::string fresh = absl::StrCat(path, ".check");
      absl::Status w = uavfarm::datasets::WriteNativeSuite(*suite, fresh);
      absl::StatusOr<std::string> want = uavfarm::base::ReadFile(fresh);
      absl::StatusOr<std::string> have = uavfarm::base::ReadFile(path);
      std::remove(fresh.c_str());
      if (!w.ok() || !want.ok()) {
        std::fprintf(stderr, "uavfarm-generate-suites: %s\n",
                     (!w.ok() ? w : want.status()).ToString().c_str());
        return 2;
      }
      if (!have.ok() || *have != *want) {
        std::fprintf(stderr, "%s: differs from what its recipe generates; run "
                     "scripts/generate-suites\n", path.c_str());
        status = 1;
      } else {
        std::printf("%s: up to date (%d tasks)\n", path.c_str(), suite->tasks_size());
      }
      continue;
    }
    if (absl::Status s = uavfarm::datasets::WriteNativeSuite(*suite, path); !s.ok()) {
      std::fprintf(stderr, "uavfarm-generate-suites: %s\n", s.ToString().c_str());
      return 2;
    }
    std::printf("wrote %s (%d tasks)\n", path.c_str(), suite->tasks_size());
  }
  return status;
}
