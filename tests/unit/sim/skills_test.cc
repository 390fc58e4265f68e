#include <cmath>
#include <string>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "sim_worker/skills/skills.h"

namespace uavfarm::skills {
namespace {

using ::testing::HasSubstr;

v1::State At(double x, double y, double z, double yaw = 0) {
  v1::State s;
  s.set_x(x), s.set_y(y), s.set_z(z), s.set_yaw(yaw);
  return s;
}

v1::SceneObject Cylinder(const std::string& name, double x, double y, double radius,
                         double height) {
  v1::SceneObject o;
  o.set_name(name);
  *o.mutable_position() = At(x, y, -height / 2);  // Standing on the ground.
  o.set_radius(radius);
  o.set_height(height);
  return o;
}

std::unique_ptr<Drone> Make(bool airborne = true, v1::SimSettings settings = {},
                            std::vector<v1::SceneObject> scene = {}) {
  absl::StatusOr<std::unique_ptr<Drone>> d =
      Drone::Create(settings, At(0, 0, -10), airborne, std::move(scene));
  EXPECT_TRUE(d.ok()) << d.status();
  return std::move(*d);
}

TEST(DroneTest, RejectsBadStartsAndSettings) {
  EXPECT_THAT(Drone::Create({}, At(std::nan(""), 0, -10), true).status().message(),
              HasSubstr("x"));
  EXPECT_THAT(Drone::Create({}, At(0, 0, 5), true).status().message(), HasSubstr("ground"));
  v1::SimSettings s;
  s.set_vehicle_profile("blimp");
  EXPECT_EQ(Drone::Create(s, At(0, 0, -10), true).status().code(), absl::StatusCode::kNotFound);
  s = {};
  s.set_noise_profile("loud");
  EXPECT_EQ(Drone::Create(s, At(0, 0, -10), true).status().code(), absl::StatusCode::kNotFound);
}

// The published advanced ground truth records AirSim's take-off as dz = -1.5; the climb is never
// less, so Python's round() in the published renderers makes it 2 m ("Take off.").
TEST(DroneTest, TakeoffClimbsTheGroundTruthsOnePointFiveMetres) {
  for (bool airborne : {false, true}) {
    auto d = Make(airborne);
    ASSERT_TRUE(d->Takeoff().ok());
    const v1::SkillCall& call = d->trace().calls(0);
    const double climb = call.before().z() - call.after().z();
    EXPECT_GE(climb, 1.5) << airborne;
    EXPECT_LT(climb, 1.5 + 2 * kSettlePositionM) << airborne;
  }
}

TEST(DroneTest, TakeoffLeavesTheGroundAndLandTouchesDown) {
  auto d = Make(/*airborne=*/false);
  EXPECT_EQ(d->LandStatus().value(), 0);
  ASSERT_TRUE(d->Takeoff().ok());
  EXPECT_NEAR(d->TrueState().z(), d->world().GroundRestZ() - kTakeoffClimbM,
              2 * kSettlePositionM);
  EXPECT_EQ(d->LandStatus().value(), 1);
  ASSERT_TRUE(d->FlyTo({3, 4, -6}).ok());
  ASSERT_TRUE(d->Land().ok());
  EXPECT_NEAR(d->TrueState().z(), d->world().GroundRestZ(), 0.02);
  EXPECT_NEAR(d->TrueState().x(), 3, 0.1);
  EXPECT_EQ(d->LandStatus().value(), 0);
  EXPECT_FALSE(d->GetCollision().value());
  EXPECT_TRUE(d->Land().ok());  // Landing when landed is a no-op.
}

TEST(DroneTest, TakeoffWhileMovingIsRefused) {
  auto d = Make();
  ASSERT_TRUE(d->MoveVelocity(2, 0, 0, 1.0).ok());
  const absl::Status s = d->Takeoff();
  EXPECT_EQ(s.code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(s.message(), HasSubstr("moving"));
}

TEST(DroneTest, BadArgumentsAreErrorsNamingTheArgument) {
  auto d = Make();
  struct Case {
    absl::Status status;
    const char* needle;
  };
  const Case cases[] = {
      {d->FlyTo({0, std::nan(""), -10}), "point[1]"},
      {d->FlyTo({20000, 0, -10}), "10 km"},
      {d->FlyTo({0, 0, 3}), "below the ground"},
      {d->FlyTo({5, 0, -10}, 0), "speed"},
      {d->FlyTo({5, 0, -10}, -1), "speed"},
      {d->FlyTo({5, 0, -10}, INFINITY), "speed"},
      {d->FlyPath({}), "points"},
      {d->FlyPath({{1, 1, -10}, {1, 1, NAN}}), "points[1][2]"},
      {d->SetYaw(NAN), "yaw"},
      {d->RotateYaw(1000), "yaw_rate"},
      {d->RotateYaw(10, 0), "duration"},
      {d->MoveVelocity(1, INFINITY, 0), "vy"},
      {d->MoveVelocity(100, 0, 0), "limits"},
      {d->MoveVelocityBody({1, 0, 0}, -2), "duration"},
  };
  for (const Case& c : cases) {
    EXPECT_EQ(c.status.code(), absl::StatusCode::kInvalidArgument) << c.needle;
    EXPECT_THAT(c.status.message(), HasSubstr(c.needle));
  }
  // Nothing moved, and every failed call is in the trace with its error.
  EXPECT_NEAR(d->TrueState().x(), 0, 1e-6);
  const v1::Trace t = d->Trace();
  ASSERT_EQ(t.calls_size(), static_cast<int>(std::size(cases)));
  EXPECT_EQ(t.calls(0).name(), "fly_to");
  EXPECT_THAT(t.calls(0).error(), HasSubstr("point[1]"));
}

TEST(DroneTest, GettersReportTheObservedState) {
  auto d = Make();
  ASSERT_TRUE(d->FlyTo({5, -3, -12}).ok());
  ASSERT_TRUE(d->SetYaw(-90).ok());
  const Point p = d->GetDronePosition().value();
  EXPECT_NEAR(p[0], 5, 0.05);
  EXPECT_NEAR(p[1], -3, 0.05);
  EXPECT_NEAR(p[2], -12, 0.05);
  EXPECT_NEAR(d->GetYaw().value(), 270, 1.0);  // [0, 360) as the wrapper.
  const v1::State s = d->GetState().value();
  EXPECT_NEAR(s.yaw(), 270, 1.0);
  EXPECT_NEAR(d->GetDistance().value(), 12, 0.05);
  // A getter takes no simulated time and has before == after.
  const v1::SkillCall& last = d->trace().calls(d->trace().calls_size() - 1);
  EXPECT_EQ(last.t_start(), last.t_end());
  EXPECT_EQ(last.before().SerializeAsString(), last.after().SerializeAsString());
}

TEST(DroneTest, GetPositionLooksUpTheScene) {
  auto d = Make(true, {}, {Cylinder("turbine1", 30, 40, 2, 20)});
  const Point p = d->GetPosition("turbine1").value();
  EXPECT_DOUBLE_EQ(p[0], 30);
  EXPECT_DOUBLE_EQ(p[1], 40);
  const absl::Status missing = d->GetPosition("tree").status();
  EXPECT_EQ(missing.code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(missing.message(), HasSubstr("turbine1"));
}

TEST(DroneTest, VelocitySkillsLastTheirDurationThenBrake) {
  auto d = Make();
  ASSERT_TRUE(d->MoveVelocity(1, 0, 0).ok());
  const v1::SkillCall c = d->trace().calls(d->trace().calls_size() - 1);
  EXPECT_NEAR(c.t_end() - c.t_start(), 0.2, 0.004);
  EXPECT_GT(d->world().state().velocity_mps.x(), 0.2);
  // Body frame: facing east, "forward" is +y in the world.
  ASSERT_TRUE(d->SetYaw(90).ok());
  const v1::State before = d->TrueState();
  ASSERT_TRUE(d->MoveVelocityBody({2, 0, 0}, 2.0).ok());
  ASSERT_TRUE(d->SetYaw(90).ok());  // Lets it brake to a hover.
  const v1::State after = d->TrueState();
  EXPECT_GT(after.y() - before.y(), 3.0);
  EXPECT_NEAR(after.x(), before.x(), 0.3);
}

TEST(DroneTest, RotateYawTurnsAtTheRateForOneSecond) {
  auto d = Make();
  ASSERT_TRUE(d->RotateYaw(30).ok());
  const v1::SkillCall c = d->trace().calls(d->trace().calls_size() - 1);
  EXPECT_NEAR(c.t_end() - c.t_start(), 1.0, 0.004);
  EXPECT_NEAR(d->TrueState().yaw(), 30, 4.0);
  ASSERT_TRUE(d->RotateYaw(-45).ok());
  ASSERT_TRUE(d->SetYaw(d->GetYaw().value()).ok());
  EXPECT_NEAR(d->TrueState().yaw(), 345, 4.0);
}

TEST(DroneTest, FlyPathGoesThroughEveryPointInOneCall) {
  auto d = Make();
  ASSERT_TRUE(d->FlyPath({{5, 0, -10}, {5, 5, -10}, {0, 5, -10}}).ok());
  EXPECT_NEAR(d->TrueState().x(), 0, 0.05);
  EXPECT_NEAR(d->TrueState().y(), 5, 0.05);
  double max_x = 0, max_y = 0;
  for (const v1::TraceSample& s : d->trace().samples()) {
    max_x = std::max(max_x, s.state().x());
    max_y = std::max(max_y, s.state().y());
  }
  EXPECT_GT(max_x, 4.5);
  EXPECT_EQ(d->trace().calls_size(), 1);
}

TEST(DroneTest, GoHomeAndResetReturnToTheStart) {
  auto d = Make();
  ASSERT_TRUE(d->FlyTo({10, 10, -15}).ok());
  ASSERT_TRUE(d->GoHome().ok());
  EXPECT_NEAR(d->TrueState().x(), 0, 0.05);
  EXPECT_NEAR(d->TrueState().z(), -10, 0.05);
  ASSERT_TRUE(d->FlyTo({10, 10, -15}).ok());
  ASSERT_TRUE(d->SetYaw(45).ok());
  ASSERT_TRUE(d->Reset().ok());
  EXPECT_DOUBLE_EQ(d->TrueState().x(), 0);
  EXPECT_DOUBLE_EQ(d->TrueState().z(), -10);
  EXPECT_NEAR(d->TrueState().yaw(), 0, 1e-9);
}

// A ground start's home is on the ground: go_home flies over it and lands there as land() does.
TEST(DroneTest, GoHomeFromAGroundStartLandsAtHomeLikeLand) {
  auto home = Make(/*airborne=*/false);
  ASSERT_TRUE(home->Takeoff().ok());
  ASSERT_TRUE(home->FlyTo({6, -4, -5}).ok());
  ASSERT_TRUE(home->GoHome().ok());
  EXPECT_NEAR(home->TrueState().x(), 0, 0.1);
  EXPECT_NEAR(home->TrueState().y(), 0, 0.1);
  EXPECT_NEAR(home->TrueState().z(), home->world().GroundRestZ(), 0.02);
  EXPECT_EQ(home->LandStatus().value(), 0);

  // land() from the same height over home comes to rest where go_home did.
  auto land = Make(/*airborne=*/false);
  ASSERT_TRUE(land->Takeoff().ok());
  ASSERT_TRUE(land->FlyTo({0, 0, -5}).ok());
  ASSERT_TRUE(land->Land().ok());
  EXPECT_EQ(land->LandStatus().value(), 0);
  const v1::SkillCall& went = home->trace().calls(home->trace().calls_size() - 1);
  const v1::SkillCall& landed = land->trace().calls(land->trace().calls_size() - 1);
  EXPECT_NEAR(went.after().z(), landed.after().z(), 0.02);
}

TEST(DroneTest, CollisionsAreReportedAndSkillsNeverHang) {
  // A wide tower between the start and the target: the vehicle runs into it.
  auto d = Make(true, {}, {Cylinder("tower", 5, 0, 1.5, 40)});
  const absl::Status s = d->FlyTo({10, 0, -10});
  EXPECT_TRUE(d->GetCollision().value());
  EXPECT_TRUE(d->Trace().collided());
  if (!s.ok()) {
    EXPECT_EQ(s.code(), absl::StatusCode::kDeadlineExceeded) << s;
  }
  EXPECT_LT(d->sim_time_s(), 10.0 / 2 + 2.0 / 3 + 10.5);  // Within the skill's timeout.
  ASSERT_TRUE(d->Reset().ok());
  EXPECT_FALSE(d->GetCollision().value());
}

TEST(DroneTest, SimulatedTimeBudgetIsEnforced) {
  v1::SimSettings s;
  s.set_max_sim_time_s(5);
  auto d = Make(true, s);
  const absl::Status status = d->FlyTo({50, 0, -10});
  EXPECT_EQ(status.code(), absl::StatusCode::kResourceExhausted);
  EXPECT_THAT(status.message(), HasSubstr("budget"));
  EXPECT_LE(d->sim_time_s(), 5.01);
  EXPECT_EQ(d->SetYaw(90).code(), absl::StatusCode::kResourceExhausted);
}

TEST(DroneTest, TraceSamplesAtTenHertz) {
  auto d = Make();
  ASSERT_TRUE(d->FlyTo({10, 0, -10}).ok());
  const v1::Trace t = d->Trace();
  EXPECT_NEAR(t.samples_size(), t.sim_time_s() / 0.1, 1.5);
  EXPECT_GT(t.sim_time_s(), 5);
}

TEST(DroneTest, SameSeedGivesABitIdenticalTrace) {
  auto fly = [](uint64_t seed) {
    v1::SimSettings s;
    s.set_noise_profile("airsim-like");
    s.set_seed(seed);
    auto d = Make(true, s);
    EXPECT_TRUE(d->Takeoff().ok());
    EXPECT_TRUE(d->FlyTo({5, 5, -14}).ok());
    EXPECT_TRUE(d->SetYaw(135).ok());
    EXPECT_TRUE(d->GetDronePosition().ok());
    EXPECT_TRUE(d->MoveVelocity(1, 0, 0).ok());
    return d->Trace().SerializeAsString();
  };
  const std::string a = fly(7), b = fly(7), c = fly(8);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
}

// --- Generic dispatch ---------------------------------------------------------------------

TEST(CallTest, EverySkillInTheTableIsBound) {
  auto d = Make(true, {}, {Cylinder("box", 20, 20, 1, 2)});
  const std::vector<std::pair<std::string, std::vector<SkillValue>>> calls = {
      {"get_yaw", {}},
      {"get_drone_position", {}},
      {"get_state", {}},
      {"get_position", {SkillValue::String("box")}},
      {"fly_to", {SkillValue::Numbers({2, 0, -10})}},
      {"fly_path", {SkillValue::List({SkillValue::Numbers({2, 2, -10})})}},
      {"set_yaw", {SkillValue::Number(30)}},
      {"rotate_yaw", {SkillValue::Number(10)}},
      {"move_velocity", {SkillValue::Number(0.5), SkillValue::Number(0), SkillValue::Number(0)}},
      {"move_velocity_body", {SkillValue::Numbers({0.5, 0, 0}), SkillValue::Number(0.5)}},
      {"get_distance", {}},
      {"land_status", {}},
      {"get_collision", {}},
      {"go_home", {}},
      {"land", {}},
      {"takeoff", {}},
      {"reset", {}},
  };
  ASSERT_EQ(calls.size(), SkillTable().size());
  for (const auto& [name, args] : calls) {
    absl::StatusOr<SkillValue> v = d->Call(name, args);
    EXPECT_TRUE(v.ok()) << name << ": " << v.status();
  }
}

TEST(CallTest, ReturnsValuesOfTheDocumentedKinds) {
  auto d = Make();
  const SkillValue pos = d->Call("get_drone_position", {}).value();
  ASSERT_EQ(pos.kind(), SkillValue::Kind::kList);
  ASSERT_EQ(pos.list().size(), 3u);
  EXPECT_NEAR(pos.list()[2].number(), -10, 1e-6);
  EXPECT_EQ(d->Call("get_state", {}).value().list().size(), 4u);
  EXPECT_EQ(d->Call("get_yaw", {}).value().kind(), SkillValue::Kind::kNumber);
  EXPECT_EQ(d->Call("get_collision", {}).value(), SkillValue::Bool(false));
  EXPECT_EQ(d->Call("land_status", {}).value(), SkillValue::Number(1));
  EXPECT_TRUE(d->Call("fly_to", {SkillValue::Numbers({3, 0, -10})}).value().is_none());
}

TEST(CallTest, BindsKeywordsAndRecordsTheScriptsText) {
  auto d = Make();
  CallSite site{"[cx + 3, cy, cz]", 12};
  ASSERT_TRUE(d->Call("fly_to", {}, {{"point", SkillValue::Numbers({3, 0, -10})},
                                     {"speed", SkillValue::Number(1)}},
                      site)
                  .ok());
  const v1::SkillCall& c = d->trace().calls(0);
  EXPECT_EQ(c.name(), "fly_to");
  EXPECT_EQ(c.args(), "[cx + 3, cy, cz]");
  EXPECT_EQ(c.line(), 12);
  EXPECT_NEAR(c.after().x() - c.before().x(), 3, 0.05);
  ASSERT_TRUE(d->Call("set_yaw", {SkillValue::Number(45)}).ok());
  EXPECT_EQ(d->trace().calls(1).args(), "45");
}

TEST(CallTest, BindingErrorsArePythonLike) {
  auto d = Make();
  auto message = [&](absl::string_view name, std::vector<SkillValue> args,
                     std::vector<std::pair<std::string, SkillValue>> kw = {}) {
    return std::string(d->Call(name, args, kw).status().message());
  };
  EXPECT_THAT(message("fly", {}), HasSubstr("no skill 'fly'"));
  EXPECT_THAT(message("fly_to", {}), HasSubstr("missing required argument 'point'"));
  EXPECT_THAT(message("fly_to", {SkillValue::String("home")}), HasSubstr("'point'"));
  EXPECT_THAT(message("fly_to", {SkillValue::Numbers({1, 2})}), HasSubstr("3 numbers"));
  EXPECT_THAT(message("fly_to", {SkillValue::List({SkillValue::Number(1), SkillValue::String("a"),
                                                   SkillValue::Number(3)})}),
              HasSubstr("point[1]"));
  EXPECT_THAT(message("get_yaw", {SkillValue::Number(1)}), HasSubstr("at most 0 arguments"));
  EXPECT_THAT(message("set_yaw", {}, {{"heading", SkillValue::Number(1)}}),
              HasSubstr("unexpected keyword argument 'heading'"));
  EXPECT_THAT(message("set_yaw", {SkillValue::Number(1)}, {{"yaw", SkillValue::Number(1)}}),
              HasSubstr("multiple values"));
  EXPECT_THAT(message("get_position", {SkillValue::Number(1)}), HasSubstr("string"));
  EXPECT_EQ(d->Call("fly", {}).status().code(), absl::StatusCode::kNotFound);
  // Argument-conversion failures of a known skill are recorded as failed calls.
  EXPECT_GE(d->trace().calls_size(), 3);
}

TEST(SkillValueTest, ReprIsPythonLike) {
  EXPECT_EQ(SkillValue().Repr(), "None");
  EXPECT_EQ(SkillValue::Bool(true).Repr(), "True");
  EXPECT_EQ(SkillValue::Number(2.5).Repr(), "2.5");
  EXPECT_EQ(SkillValue::String("a").Repr(), "'a'");
  EXPECT_EQ(SkillValue::Numbers({1, -2, 3.25}).Repr(), "[1, -2, 3.25]");
  EXPECT_NE(SkillValue::Number(1), SkillValue::Bool(true));
}

}  // namespace
}  // namespace uavfarm::skills
