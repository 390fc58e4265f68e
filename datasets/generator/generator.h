// Procedural task suites: seeded, deterministic generation of tasks with programmed ground truth.
//
// A suite is generated from a recipe — a name, a seed and a count per family. Task k of a family
// is drawn from a seed derived from (suite seed, family name, k), so adding a family or changing
// one family's count leaves every other family's tasks unchanged. A draw whose ground truth
// repeats an earlier task of the suite is redrawn (from the next derived seed), so a suite never
// holds the same flight twice. Every task is checked before it is returned: each transition is
// a pure move or a pure turn (one skill call) and exceeds the published detection thresholds.
// Advanced-style tasks get their complexity from the rule in complexity.h; basic-style tasks are
// unlabelled, as the published basic set is.
//
// This library never runs the simulator; oracle flights of generated suites are done by
// `scripts/generate-suites` (uavfarm-generate-suites) and the tests.
#ifndef UAVFARM_DATASETS_GENERATOR_GENERATOR_H_
#define UAVFARM_DATASETS_GENERATOR_GENERATOR_H_

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "uavfarm/v1/task.pb.h"

namespace uavfarm::datasets::gen {

struct SuiteRecipe {
  std::string name;    // Suite name; task ids are "<name>/<n>", n from 1.
  uint64_t seed = 1;
  std::vector<std::pair<std::string, int>> families;  // (family, task count), in suite order.
  std::string source;  // Provenance written into the suite ("" = describe the recipe).
};

// Generates the suite; InvalidArgument for an unknown family, a non-positive count or an empty
// name, Internal if a family cannot produce a valid distinct task (a generator bug).
absl::StatusOr<v1::Suite> GenerateSuite(const SuiteRecipe& recipe);

// The recipes of the suites shipped in datasets/suites/: "uavfarm-basic", "uavfarm-advanced".
const std::vector<SuiteRecipe>& ShippedRecipes();

// The file a shipped suite lives in, relative to the repository root.
std::string ShippedSuitePath(absl::string_view name);

// The checks GenerateSuite applies to each task: pure moves or turns, all detectable, start
// set. The error names the task id.
absl::Status CheckGeneratedTask(const v1::Task& task);

}  // namespace uavfarm::datasets::gen

#endif  // UAVFARM_DATASETS_GENERATOR_GENERATOR_H_
