// The oracle: flies a task's ground truth through the skill API and scores what the simulator
// made of it, to show that the simulator itself introduces no errors (the paper validated its
// tasks the same way before using them).
//
// Each ground-truth transition becomes one skill call: a pure translation is fly_to(commanded
// position + [dx, dy, dz]) and a pure turn is set_yaw(commanded heading + dyaw), except that a
// first transition that is exactly the take-off climb [0, 0, -kTakeoffClimbM, 0] is flown as
// takeoff(), so validation also checks the take-off against the ground truth; the
// commanded position and heading start at the task's start state and accumulate the transitions
// exactly (so sensor noise never accumulates into the plan). A transition that both moves and
// turns is an error: one skill cannot fly it. The trace is then segmented with the preset's
// detection thresholds and matched against the ground truth with the positional (paper) matcher.
#ifndef UAVFARM_SIM_WORKER_ORACLE_ORACLE_H_
#define UAVFARM_SIM_WORKER_ORACLE_ORACLE_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "scoring/match.h"
#include "uavfarm/v1/sim.pb.h"
#include "uavfarm/v1/task.pb.h"

namespace uavfarm::skills {

// The start the published code resets to when a task has none: [0, 0, -10], facing north.
v1::State TaskStart(const v1::Task& task);

// Per-task noise seed: the settings' seed mixed with the task id, so tasks are independent and a
// re-run is identical.
uint64_t TaskSeed(uint64_t seed, const std::string& task_id);

// Flies the ground truth of `task` with `settings` (whose seed is used as given). Errors from
// the plan (combined move+turn) or from the flight (a skill failing) are returned.
absl::StatusOr<v1::Trace> FlyGroundTruth(const v1::Task& task, const v1::SimSettings& settings);

struct TaskValidation {
  std::string task_id;
  absl::Status flight = absl::OkStatus();  // Why the flight failed, if it did.
  v1::Trace trace;
  std::vector<v1::DetectedAction> detected;
  scoring::MatchResult match;
  // |detected - ground truth| per axis (yaw wrapped) of each compared pair: the k-th detected
  // action against the k-th transition, for k below both counts.
  std::vector<v1::Action> errors;
  // Largest of `errors` over the pairs, for reporting margins.
  double worst_position_error_m = 0;
  double worst_yaw_error_deg = 0;
  bool passed() const { return flight.ok() && match.success; }
};

// Flies and scores one task; the noise seed is TaskSeed(settings.seed(), task.id()).
TaskValidation ValidateTask(const v1::Task& task, const v1::SimSettings& settings,
                            const scoring::Preset& preset);

struct SuiteValidation {
  std::vector<TaskValidation> tasks;
  int passed = 0;
  bool all_passed() const { return passed == static_cast<int>(tasks.size()); }
};

SuiteValidation ValidateSuite(const v1::Suite& suite, const v1::SimSettings& settings,
                              const scoring::Preset& preset);

// How far the compared pairs of a suite's oracle flights stay inside the tolerance on one axis:
// margin = tolerance - |detected - truth| (negative: outside, the pair fails).
struct MarginStats {
  int pairs = 0;
  double tolerance = 0;
  double min = 0, median = 0, max = 0;  // Median of an even count: mean of the middle two.
  int near_edge = 0;                    // Pairs with margin < 10 % of the tolerance.
  int outside = 0;                      // Pairs with margin < 0.
};

struct SuiteMargins {
  MarginStats dx, dy, dz, dyaw;
  MarginStats position;  // Per pair, the smallest of the three position margins.
};

// The margins of every compared pair of every task in `validation` against `preset`'s
// tolerances (all zero when nothing was compared).
SuiteMargins MarginsOf(const SuiteValidation& validation, const scoring::Preset& preset);

}  // namespace uavfarm::skills

#endif  // UAVFARM_SIM_WORKER_ORACLE_ORACLE_H_
