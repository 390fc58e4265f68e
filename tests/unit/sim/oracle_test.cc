#include "sim_worker/oracle/oracle.h"

#include <string>

#include "datasets/clgsce.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "scoring/match.h"
#include "sim_worker/skills/skills.h"

namespace uavfarm::skills {
namespace {

using ::testing::HasSubstr;

struct Case {
  const char* set;
  const char* noise;
  int tasks;
};

class PublishedSuiteTest : public ::testing::TestWithParam<Case> {};

// The paper validated its tasks so that simulator-induced errors are excluded; the farm's
// simulator must give every published task full completeness when its ground truth is flown.
TEST_P(PublishedSuiteTest, EveryTaskReachesFullCompleteness) {
  const Case& c = GetParam();
  absl::StatusOr<v1::Suite> suite = datasets::LoadClgsceSuite(UAVFARM_CLGSCE_DIR, c.set);
  ASSERT_TRUE(suite.ok()) << suite.status();
  ASSERT_EQ(suite->tasks_size(), c.tasks);
  v1::SimSettings settings;
  settings.set_noise_profile(c.noise);
  settings.set_seed(2024);
  const scoring::Preset preset = scoring::FindPreset("paper").value();
  const SuiteValidation result = ValidateSuite(*suite, settings, preset);
  for (const TaskValidation& v : result.tasks) {
    EXPECT_TRUE(v.flight.ok()) << v.task_id << ": " << v.flight;
    EXPECT_EQ(v.match.completeness, 1.0) << v.task_id;
    EXPECT_EQ(static_cast<int>(v.detected.size()), v.match.expected) << v.task_id;
    EXPECT_LT(v.worst_position_error_m, preset.tolerance_m) << v.task_id;
    EXPECT_LT(v.worst_yaw_error_deg, preset.tolerance_deg) << v.task_id;
    if (std::string(c.noise) == "off") {
      // Without noise the flown transitions are the ground truth's to the arrival bound: each
      // is the difference of two arrivals within kSettlePositionM (kSettleYawDeg) of their aim.
      EXPECT_LT(v.worst_position_error_m, 2 * kSettlePositionM) << v.task_id;
      EXPECT_LT(v.worst_yaw_error_deg, 2 * kSettleYawDeg) << v.task_id;
    }
  }
  EXPECT_TRUE(result.all_passed());
  const SuiteMargins m = MarginsOf(result, preset);
  EXPECT_GT(m.dx.pairs, 0);
  EXPECT_EQ(m.position.outside, 0);
  EXPECT_EQ(m.position.near_edge, 0);
  EXPECT_EQ(m.dyaw.near_edge, 0);
}

INSTANTIATE_TEST_SUITE_P(Clgsce, PublishedSuiteTest,
                         ::testing::Values(Case{"basic", "off", 44}, Case{"advanced", "off", 20},
                                           Case{"basic", "airsim-like", 44},
                                           Case{"advanced", "airsim-like", 20}),
                         [](const auto& info) {
                           std::string n = std::string(info.param.set) + "_" + info.param.noise;
                           for (char& ch : n) if (ch == '-') ch = '_';
                           return n;
                         });

v1::Action Move(double dx, double dy, double dz, double dyaw = 0) {
  v1::Action a;
  a.set_dx(dx), a.set_dy(dy), a.set_dz(dz), a.set_dyaw(dyaw);
  return a;
}

TEST(OracleTest, AnUndetectableTransitionFailsValidation) {
  v1::Task task;
  task.set_id("custom/small");
  task.set_start_airborne(true);
  *task.add_ground_truth() = Move(5, 0, 0);
  *task.add_ground_truth() = Move(1, 0, 0);  // Under the 2 m detection threshold.
  const TaskValidation v =
      ValidateTask(task, {}, scoring::FindPreset("paper").value());
  EXPECT_TRUE(v.flight.ok());
  EXPECT_EQ(v.match.correct, 1);
  EXPECT_DOUBLE_EQ(v.match.completeness, 0.5);
  EXPECT_FALSE(v.passed());
}

TEST(OracleTest, ACombinedMoveAndTurnIsAnError) {
  v1::Task task;
  task.set_id("custom/combined");
  task.set_start_airborne(true);
  *task.add_ground_truth() = Move(5, 0, 0, 90);
  const absl::StatusOr<v1::Trace> t = FlyGroundTruth(task, {});
  EXPECT_EQ(t.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(t.status().message(), HasSubstr("transition 1"));
}

TEST(OracleTest, AGroundTruthIntoTheGroundIsAFlightError) {
  v1::Task task;
  task.set_id("custom/dig");
  task.set_start_airborne(true);
  *task.add_ground_truth() = Move(0, 0, 15);  // From z = -10 to z = +5.
  const TaskValidation v = ValidateTask(task, {}, scoring::FindPreset("paper").value());
  EXPECT_FALSE(v.flight.ok());
  EXPECT_THAT(v.flight.message(), HasSubstr("below the ground"));
  EXPECT_FALSE(v.passed());
}

TEST(OracleTest, TaskSeedsDependOnTheTaskAndTheSeed) {
  EXPECT_EQ(TaskSeed(1, "advanced/1"), TaskSeed(1, "advanced/1"));
  EXPECT_NE(TaskSeed(1, "advanced/1"), TaskSeed(1, "advanced/2"));
  EXPECT_NE(TaskSeed(1, "advanced/1"), TaskSeed(2, "advanced/1"));
}

// The advanced tasks open with the take-off row (dz = -1.5): the oracle flies it with takeoff(),
// so validation checks the skill's climb against the ground truth, not only fly_to's.
TEST(OracleTest, TheTakeoffRowIsFlownByTakeoff) {
  absl::StatusOr<v1::Suite> suite = datasets::LoadClgsceSuite(UAVFARM_CLGSCE_DIR, "advanced");
  ASSERT_TRUE(suite.ok()) << suite.status();
  const v1::Task& task = suite->tasks(0);
  ASSERT_EQ(task.ground_truth(0).dz(), -kTakeoffClimbM);
  const TaskValidation v = ValidateTask(task, {}, scoring::FindPreset("paper").value());
  ASSERT_TRUE(v.passed());
  EXPECT_EQ(v.trace.calls(0).name(), "takeoff");
  ASSERT_FALSE(v.errors.empty());
  EXPECT_LT(v.errors[0].dz(), 2 * kSettlePositionM);
}

TEST(OracleTest, MarginsSummariseEveryComparedPairPerAxis) {
  const scoring::Preset preset = scoring::FindPreset("paper").value();  // 1 m, 4 degrees.
  SuiteValidation suite;
  suite.tasks.resize(2);
  suite.tasks[0].errors = {Move(0.0, 0.95, 0.2, 1.0), Move(0.5, 0.0, 0.0, 3.7)};
  suite.tasks[1].errors = {Move(0.1, 1.2, 0.0, 0.0)};
  const SuiteMargins m = MarginsOf(suite, preset);
  EXPECT_EQ(m.dx.pairs, 3);
  EXPECT_DOUBLE_EQ(m.dx.min, 0.5);
  EXPECT_DOUBLE_EQ(m.dx.median, 0.9);
  EXPECT_DOUBLE_EQ(m.dx.max, 1.0);
  EXPECT_EQ(m.dx.near_edge, 0);
  EXPECT_NEAR(m.dy.min, -0.2, 1e-12);
  EXPECT_EQ(m.dy.near_edge, 2);  // 0.05 and -0.2 are under 10 % of 1 m.
  EXPECT_EQ(m.dy.outside, 1);
  EXPECT_NEAR(m.position.median, 0.05, 1e-12);  // Worst axis per pair: 0.05, 0.5, -0.2.
  EXPECT_DOUBLE_EQ(m.dyaw.tolerance, 4.0);
  EXPECT_NEAR(m.dyaw.min, 0.3, 1e-12);
  EXPECT_EQ(m.dyaw.near_edge, 1);
  suite.tasks[1].errors.clear();
  EXPECT_DOUBLE_EQ(MarginsOf(suite, preset).dz.median, 0.9);  // Even count: mean of 0.8, 1.0.
  EXPECT_EQ(MarginsOf(SuiteValidation(), preset).dx.pairs, 0);
}

}  // namespace
}  // namespace uavfarm::skills
