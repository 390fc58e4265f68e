#include "sim_worker/skills/skills.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"

namespace uavfarm::skills {
namespace {

constexpr double kDegToRad = M_PI / 180.0;
// Landing: 1 m/s down to 1.5 m above the ground, then 0.3 m/s to touchdown; the vehicle counts as
// down once in contact and slower than 0.1 m/s for 0.5 s.
constexpr double kLandFastMps = 1.0;
constexpr double kLandSlowMps = 0.3;
constexpr double kLandSlowBelowM = 1.5;
constexpr double kLandedSpeedMps = 0.1;
constexpr double kLandedHoldS = 0.5;
constexpr double kTakeoffMaxSpeedMps = 0.05;  // AirSim refuses a takeoff while moving.
constexpr double kMaxDurationS = 60.0;        // Timed velocity/rate skills.

absl::Status FiniteNumber(absl::string_view skill, absl::string_view what, double v) {
  if (!std::isfinite(v)) {
    return absl::InvalidArgumentError(
        absl::StrFormat("%s: %s is %g; expected a finite number", skill, what, v));
  }
  return absl::OkStatus();
}

absl::Status ValidTarget(absl::string_view skill, absl::string_view what, const Point& p,
                         double ground_rest_z) {
  static constexpr const char* kAxis[] = {"[0]", "[1]", "[2]"};
  for (int i = 0; i < 3; ++i) {
    const std::string name = absl::StrCat(what, kAxis[i]);
    if (absl::Status s = FiniteNumber(skill, name, p[i]); !s.ok()) return s;
    if (std::abs(p[i]) > kMaxTargetM) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "%s: %s = %g m is beyond the %g km limit", skill, name, p[i], kMaxTargetM / 1000));
    }
  }
  if (p[2] > ground_rest_z) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "%s: %s[2] = %g is at or below the ground (NED z points down; the ground is z = 0, "
        "altitudes are negative); use land() to land",
        skill, what, p[2]));
  }
  return absl::OkStatus();
}

absl::Status ValidSpeed(absl::string_view skill, double speed, double limit) {
  if (absl::Status s = FiniteNumber(skill, "speed", speed); !s.ok()) return s;
  if (speed <= 0) {
    return absl::InvalidArgumentError(
        absl::StrFormat("%s: speed must be > 0 m/s, got %g", skill, speed));
  }
  if (speed > limit) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "%s: speed %g m/s exceeds the vehicle limit of %g m/s", skill, speed, limit));
  }
  return absl::OkStatus();
}

absl::Status ValidDuration(absl::string_view skill, double duration) {
  if (absl::Status s = FiniteNumber(skill, "duration", duration); !s.ok()) return s;
  if (duration <= 0 || duration > kMaxDurationS) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "%s: duration must be in (0, %g] s, got %g", skill, kMaxDurationS, duration));
  }
  return absl::OkStatus();
}

std::string FormatNumber(double v) { return SkillValue::Number(v).Repr(); }

std::string FormatPoint(const Point& p) {
  return absl::StrCat("[", FormatNumber(p[0]), ", ", FormatNumber(p[1]), ", ",
                      FormatNumber(p[2]), "]");
}

Eigen::Vector3d ToVec(const Point& p) { return Eigen::Vector3d(p[0], p[1], p[2]); }

// --- Argument conversion for Call() -----------------------------------------------------------

absl::StatusOr<double> AsNumber(absl::string_view skill, const SkillParam& param,
                                const SkillValue& v) {
  if (v.kind() == SkillValue::Kind::kNumber || v.kind() == SkillValue::Kind::kBool) {
    return v.number();
  }
  return absl::InvalidArgumentError(absl::StrFormat(
      "%s: argument '%s' must be a number, got %s %s", skill, param.name, v.TypeName(),
      v.Repr()));
}

absl::StatusOr<Point> AsPoint(absl::string_view skill, absl::string_view name,
                              const SkillValue& v) {
  if (v.kind() != SkillValue::Kind::kList || v.list().size() != 3) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "%s: argument '%s' must be a list of 3 numbers [x, y, z], got %s %s", skill, name,
        v.TypeName(), v.Repr()));
  }
  Point p;
  for (int i = 0; i < 3; ++i) {
    const SkillValue& e = v.list()[i];
    if (e.kind() != SkillValue::Kind::kNumber && e.kind() != SkillValue::Kind::kBool) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "%s: %s[%d] must be a number, got %s %s", skill, name, i, e.TypeName(), e.Repr()));
    }
    p[i] = e.number();
  }
  return p;
}

absl::Status UnknownSkillError(absl::string_view name) {
  std::vector<std::string> names;
  for (const SkillSignature& s : SkillTable()) names.push_back(s.name);
  return absl::NotFoundError(absl::StrFormat("aw has no skill '%s' (skills: %s)", name,
                                             absl::StrJoin(names, ", ")));
}

// Python-style binding of a call's arguments to `sig`'s parameters: positional first, then by
// keyword. The i-th entry points at parameter i's value, or is null for an optional one not
// given. The message of an error says what a Python function would.
absl::StatusOr<std::vector<const SkillValue*>> BindArguments(
    absl::string_view name, const SkillSignature& sig, const std::vector<SkillValue>& positional,
    const std::vector<std::pair<std::string, SkillValue>>& keyword) {
  const size_t n = sig.params.size();
  if (positional.size() > n) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "%s() takes at most %d argument%s (%d given)", name, n, n == 1 ? "" : "s",
        positional.size()));
  }
  std::vector<const SkillValue*> bound(n, nullptr);
  for (size_t i = 0; i < positional.size(); ++i) bound[i] = &positional[i];
  for (const auto& [key, value] : keyword) {
    size_t i = 0;
    while (i < n && key != sig.params[i].name) ++i;
    if (i == n) {
      return absl::InvalidArgumentError(
          absl::StrFormat("%s() got an unexpected keyword argument '%s'", name, key));
    }
    if (bound[i] != nullptr) {
      return absl::InvalidArgumentError(
          absl::StrFormat("%s() got multiple values for argument '%s'", name, key));
    }
    bound[i] = &value;
  }
  for (size_t i = 0; i < n; ++i) {
    if (bound[i] == nullptr && !sig.params[i].optional) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "%s() missing required argument '%s'", name, sig.params[i].name));
    }
  }
  return bound;
}

// The argument text a call is recorded with: the script's own when it gave one, else the
// Repr() of the arguments.
std::string ArgsText(const CallSite& site, const std::vector<SkillValue>& positional,
                     const std::vector<std::pair<std::string, SkillValue>>& keyword) {
  if (!site.args_text.empty()) return site.args_text;
  std::vector<std::string> parts;
  for (const SkillValue& v : positional) parts.push_back(v.Repr());
  for (const auto& [key, value] : keyword) parts.push_back(absl::StrCat(key, "=", value.Repr()));
  return absl::StrJoin(parts, ", ");
}

// fly_path's list of [x, y, z] points.
absl::StatusOr<std::vector<Point>> AsPointList(absl::string_view skill, const SkillValue& v) {
  if (v.kind() != SkillValue::Kind::kList) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "fly_path: argument 'points' must be a list of [x, y, z] points, got %s %s",
        v.TypeName(), v.Repr()));
  }
  std::vector<Point> points;
  for (size_t i = 0; i < v.list().size(); ++i) {
    absl::StatusOr<Point> p = AsPoint(skill, absl::StrFormat("points[%d]", i), v.list()[i]);
    if (!p.ok()) return p.status();
    points.push_back(*p);
  }
  return points;
}

}  // namespace

// --- Skill table ------------------------------------------------------------------------------

const std::vector<SkillSignature>& SkillTable() {
  static const auto* table = new std::vector<SkillSignature>{
      {"takeoff", {}, "None"},
      {"land", {}, "None"},
      {"go_home", {}, "None"},
      {"fly_to", {{"point", "point"}, {"speed", "number", true}}, "None"},
      {"fly_path", {{"points", "points"}, {"speed", "number", true}}, "None"},
      {"set_yaw", {{"yaw", "number"}}, "None"},
      {"get_yaw", {}, "float"},
      {"rotate_yaw", {{"yaw_rate", "number"}, {"duration", "number", true}}, "None"},
      {"get_drone_position", {}, "list"},
      {"get_state", {}, "list"},
      {"get_position", {{"object_name", "string"}}, "list"},
      {"move_velocity_body", {{"velocity", "vector3"}, {"duration", "number"}}, "None"},
      {"move_velocity",
       {{"vx", "number"}, {"vy", "number"}, {"vz", "number"}, {"duration", "number", true}},
       "None"},
      {"get_distance", {}, "float"},
      {"land_status", {}, "float"},
      {"get_collision", {}, "bool"},
      {"reset", {}, "None"},
  };
  return *table;
}

const SkillSignature* FindSkill(absl::string_view name) {
  for (const SkillSignature& s : SkillTable()) {
    if (name == s.name) return &s;
  }
  return nullptr;
}

// --- Construction -----------------------------------------------------------------------------

Drone::Drone(DroneConfig config) : config_(std::move(config)) {}

absl::StatusOr<std::unique_ptr<Drone>> Drone::Create(const v1::SimSettings& settings,
                                                     const v1::State& start,
                                                     bool start_airborne,
                                                     std::vector<v1::SceneObject> scene) {
  DroneConfig config;
  config.settings = settings;
  config.start = start;
  config.start_airborne = start_airborne;
  config.scene = std::move(scene);
  return Create(std::move(config));
}

absl::StatusOr<std::unique_ptr<Drone>> Drone::Create(DroneConfig config) {
  std::unique_ptr<Drone> drone(new Drone(std::move(config)));
  if (absl::Status s = drone->Init(); !s.ok()) return s;
  return drone;
}

absl::Status Drone::Init() {
  const v1::SimSettings& s = config_.settings;
  absl::StatusOr<physics::VehicleProfile> profile = physics::FindVehicleProfile(s.vehicle_profile());
  if (!profile.ok()) return profile.status();
  profile_ = *profile;
  absl::StatusOr<physics::NoiseProfile> noise = physics::FindNoiseProfile(s.noise_profile());
  if (!noise.ok()) return noise.status();

  physics::WorldOptions options;
  options.physics_step_s = s.physics_step_s() == 0 ? 0.003 : s.physics_step_s();
  options.scene = config_.scene;
  absl::StatusOr<std::unique_ptr<physics::World>> world = physics::World::Create(profile_, options);
  if (!world.ok()) return world.status();
  world_ = std::move(*world);
  controller_ = std::make_unique<control::FlightController>(profile_, options.gravity_mps2,
                                                            config_.limits, config_.gains);
  call_noise_ = std::make_unique<physics::SensorNoise>(*noise, physics::DeriveSeed(s.seed(), 1));
  sample_noise_ =
      std::make_unique<physics::SensorNoise>(*noise, physics::DeriveSeed(s.seed(), 2));

  if (!std::isfinite(s.max_sim_time_s()) || s.max_sim_time_s() < 0) {
    return absl::InvalidArgumentError(
        absl::StrFormat("max_sim_time_s must be >= 0, got %g", s.max_sim_time_s()));
  }
  budget_s_ = s.max_sim_time_s() == 0 ? kDefaultSimBudgetS : s.max_sim_time_s();
  double rate = s.control_rate_hz() == 0 ? profile_.default_control_rate_hz : s.control_rate_hz();
  if (!std::isfinite(rate) || rate < 0) {
    return absl::InvalidArgumentError(
        absl::StrFormat("control_rate_hz must be >= 0, got %g", s.control_rate_hz()));
  }
  steps_per_control_ =
      rate == 0 ? 1 : std::max(1, static_cast<int>(std::lround(1.0 / (rate * world_->step_s()))));
  if (!(config_.trace_sample_period_s > 0)) {
    return absl::InvalidArgumentError("trace_sample_period_s must be > 0");
  }
  tilt_lead_s_ = config_.gains.attitude > 0 ? 1.0 / config_.gains.attitude : 0.0;
  steps_per_sample_ = std::max(
      1, static_cast<int>(std::lround(config_.trace_sample_period_s / world_->step_s())));

  const v1::State& start = config_.start;
  for (auto [v, name] : {std::pair{start.x(), "x"}, {start.y(), "y"}, {start.z(), "z"},
                         {start.yaw(), "yaw"}}) {
    if (!std::isfinite(v) || std::abs(v) > kMaxTargetM) {
      return absl::InvalidArgumentError(
          absl::StrFormat("start state: %s = %g must be finite and within 10 km", name, v));
    }
  }
  if (config_.start_airborne && start.z() > world_->GroundRestZ()) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "start state: z = %g is not above the ground for an airborne start", start.z()));
  }
  PlaceAtStart();
  return absl::OkStatus();
}

void Drone::PlaceAtStart() {
  const v1::State& start = config_.start;
  const bool airborne = config_.start_airborne;
  const Eigen::Vector3d position(start.x(), start.y(),
                                 airborne ? start.z() : world_->GroundRestZ());
  world_->Reset(position, start.yaw() * kDegToRad, airborne ? world_->HoverSignal() : 0.0);
  armed_ = airborne;
  path_.reset();
  turn_.reset();
  velocity_command_.reset();
  braking_ = false;
  descend_speed_mps_ = 0;
  hold_position_ = position;
  hold_yaw_deg_ = start.yaw();
  commands_.fill(world_->motor_signals()[0]);
}

// --- Recording --------------------------------------------------------------------------------

v1::State Drone::Observe() { return call_noise_->Observe(world_->TrueState()); }

absl::Status Drone::Record(absl::string_view name, std::string args_text,
                           absl::FunctionRef<absl::Status()> body) {
  const int index = trace_.calls_size();
  {
    v1::SkillCall* call = trace_.add_calls();
    call->set_name(std::string(name));
    call->set_args(std::move(args_text));
    *call->mutable_before() = Observe();
    call->set_t_start(world_->time_s());
  }
  const absl::Status status = body();
  v1::SkillCall* call = trace_.mutable_calls(index);
  *call->mutable_after() = Observe();
  call->set_t_end(world_->time_s());
  if (!status.ok()) call->set_error(std::string(status.message()));
  return status;
}

v1::Trace Drone::Trace() const {
  v1::Trace t = trace_;
  t.set_sim_time_s(world_->time_s());
  t.set_collided(ever_collided_);
  return t;
}

// --- Simulation loop --------------------------------------------------------------------------

bool Drone::landed() const {
  return !armed_ ||
         (world_->touching_ground() && world_->state().velocity_mps.norm() < kLandedSpeedMps);
}

control::Setpoint Drone::CurrentSetpoint() {
  control::Setpoint sp;
  if (!armed_) return sp;  // Motors off.
  const double dt = world_->step_s();
  double yaw_deg = hold_yaw_deg_, yaw_rate_dps = 0;
  if (turn_) turn_->At((world_->steps() - turn_start_step_) * dt, &yaw_deg, &yaw_rate_dps);
  sp.yaw_rad = yaw_deg * kDegToRad;
  sp.yaw_rate_rps = yaw_rate_dps * kDegToRad;
  if (velocity_command_ || braking_) {
    sp.mode = control::Setpoint::Mode::kVelocity;
    sp.velocity = velocity_command_ ? *velocity_command_ : Eigen::Vector3d::Zero();
    return sp;
  }
  sp.mode = control::Setpoint::Mode::kPosition;
  if (path_) {
    const double t = (world_->steps() - path_start_step_) * dt;
    const control::PathTrajectory::Sample s = path_->At(t);
    sp.position = s.position;
    sp.velocity = s.velocity;
    sp.acceleration = s.acceleration;
    // A horizontal acceleration needs a tilt, which the attitude loop reaches about one of its
    // time constants (1 / attitude gain) late; feeding the horizontal acceleration forward that
    // much early cancels the lag that otherwise leaves the vehicle 2-3 cm behind the reference
    // where it ends. Thrust along z responds within the motor lag, so z is not led.
    sp.acceleration.head<2>() = path_->At(t + tilt_lead_s_).acceleration.head<2>();
  } else {
    sp.position = hold_position_;
    if (descend_speed_mps_ > 0) sp.velocity.z() = descend_speed_mps_;
  }
  return sp;
}

void Drone::StepOnce() {
  if (descend_speed_mps_ > 0) {
    // The landing reference sinks at the scheduled speed, ending a little under the ground so
    // the vehicle keeps pressing down until it is detected as landed.
    const double height = world_->GroundRestZ() - hold_position_.z();
    descend_speed_mps_ = height > kLandSlowBelowM ? kLandFastMps : kLandSlowMps;
    hold_position_.z() = std::min(hold_position_.z() + descend_speed_mps_ * world_->step_s(),
                                  world_->GroundRestZ() + 0.2);
  }
  if (world_->steps() % steps_per_control_ == 0) {
    commands_ = controller_->Update(world_->state(), CurrentSetpoint());
  }
  world_->Step(commands_);
  if (world_->collided()) ever_collided_ = true;
  if (braking_ && world_->state().velocity_mps.norm() < kLandedSpeedMps) {
    braking_ = false;
    hold_position_ = world_->state().position_m;
  }
  if (world_->steps() % steps_per_sample_ == 0) {
    v1::TraceSample* sample = trace_.add_samples();
    sample->set_t(world_->time_s());
    *sample->mutable_state() = sample_noise_->Observe(world_->TrueState());
  }
}

absl::Status Drone::Advance(absl::string_view what, double timeout_s,
                            absl::FunctionRef<bool()> done) {
  const double start = world_->time_s();
  while (!done()) {
    if (world_->time_s() >= budget_s_) {
      return absl::ResourceExhaustedError(absl::StrFormat(
          "%s: the simulated-time budget of %g s is spent", what, budget_s_));
    }
    if (world_->time_s() - start >= timeout_s) {
      const Eigen::Vector3d target = path_ ? path_->end() : hold_position_;
      return absl::DeadlineExceededError(absl::StrFormat(
          "%s: did not finish within its %.1f s simulated-time timeout (%.2f m from the target, "
          "speed %.2f m/s)",
          what, timeout_s, (world_->state().position_m - target).norm(),
          world_->state().velocity_mps.norm()));
    }
    StepOnce();
    if (!world_->state().position_m.allFinite() || !world_->state().velocity_mps.allFinite()) {
      return absl::InternalError(absl::StrCat(what, ": the simulation diverged"));
    }
  }
  return absl::OkStatus();
}

bool Drone::Settled(const Eigen::Vector3d& target, double yaw_deg) const {
  const physics::RigidBodyState& s = world_->state();
  return (s.position_m - target).norm() < kSettlePositionM &&
         s.velocity_mps.norm() < kSettleSpeedMps &&
         std::abs(control::ShortestTurnDeg(physics::YawDegrees(s.orientation), yaw_deg)) <
             kSettleYawDeg &&
         std::abs(s.angular_velocity_rps.z()) < kSettleYawRateDps * kDegToRad;
}

absl::Status Drone::DoLand(absl::string_view what) {
  HoldHere();
  descend_speed_mps_ = kLandFastMps;
  const double height = world_->GroundRestZ() - world_->state().position_m.z();
  const int hold_steps = static_cast<int>(std::lround(kLandedHoldS / world_->step_s()));
  int still_steps = 0;
  const absl::Status s = Advance(what, std::max(0.0, height) / kLandSlowMps + 20.0, [&] {
    // Resting on something (a roof, a box) while the reference sinks on: down as well.
    const bool blocked = hold_position_.z() - world_->state().position_m.z() > 0.5;
    const bool down = (world_->touching_ground() || blocked) &&
                      world_->state().velocity_mps.norm() < kLandedSpeedMps;
    still_steps = down ? still_steps + 1 : 0;
    return still_steps >= hold_steps;
  });
  descend_speed_mps_ = 0;
  hold_position_ = world_->state().position_m;
  if (s.ok()) armed_ = false;
  return s;
}

void Drone::HoldHere() {
  path_.reset();
  velocity_command_.reset();
  braking_ = false;
  descend_speed_mps_ = 0;
  hold_position_ = world_->state().position_m;
}

absl::Status Drone::DoFlyPath(absl::string_view what, std::vector<Eigen::Vector3d> points,
                              double speed_mps, double accel_mps2) {
  velocity_command_.reset();
  braking_ = false;
  descend_speed_mps_ = 0;
  armed_ = true;
  points.insert(points.begin(), world_->state().position_m);
  absl::StatusOr<control::PathTrajectory> path =
      control::PathTrajectory::Create(points, speed_mps, accel_mps2, config_.move_smoothing_s);
  if (!path.ok()) return absl::InvalidArgumentError(absl::StrCat(what, ": ", path.status().message()));
  path_ = std::move(*path);
  path_start_step_ = world_->steps();
  const Eigen::Vector3d end = path_->end();
  const double duration = path_->duration();
  const double dt = world_->step_s();
  const absl::Status s = Advance(what, duration + 10.0, [&] {
    return (world_->steps() - path_start_step_) * dt >= duration && Settled(end, hold_yaw_deg_);
  });
  path_.reset();
  hold_position_ = end;
  return s;
}

absl::Status Drone::DoTurnTo(absl::string_view what, double delta_deg, double rate_dps,
                             double accel_dps2, bool settle) {
  // A vehicle still braking after a velocity command keeps braking while it turns and then
  // holds where it stopped, rather than flying back to an older hold position.
  if (velocity_command_) braking_ = true;
  velocity_command_.reset();
  armed_ = true;
  // Start from the actual heading, unwrapped next to the held one.
  const double actual = physics::YawDegrees(world_->state().orientation);
  const double start = hold_yaw_deg_ + control::ShortestTurnDeg(hold_yaw_deg_, actual);
  turn_ = control::YawTrajectory(start, delta_deg, rate_dps, accel_dps2,
                                 settle ? config_.turn_smoothing_s : 0.0);
  turn_start_step_ = world_->steps();
  const double end = turn_->end_deg();
  const double duration = turn_->duration();
  const double dt = world_->step_s();
  const absl::Status s = Advance(what, duration + (settle ? 5.0 : 1.0), [&] {
    if ((world_->steps() - turn_start_step_) * dt < duration) return false;
    return !settle || Settled(hold_position_, end);
  });
  turn_.reset();
  hold_yaw_deg_ = end;
  return s;
}

absl::Status Drone::DoVelocity(absl::string_view what, const Eigen::Vector3d& velocity_ned,
                               double duration_s) {
  path_.reset();
  braking_ = false;
  descend_speed_mps_ = 0;
  armed_ = true;
  velocity_command_ = velocity_ned;
  const double start = world_->time_s();
  const absl::Status s = Advance(what, duration_s + 1.0, [&] {
    return world_->time_s() - start >= duration_s - 1e-9;
  });
  velocity_command_.reset();
  braking_ = true;
  return s;
}

// --- Skills -----------------------------------------------------------------------------------

absl::Status Drone::Takeoff() {
  return Record("takeoff", "", [&]() -> absl::Status {
    const double speed = world_->state().velocity_mps.norm();
    if (!landed() && speed > kTakeoffMaxSpeedMps) {
      return absl::FailedPreconditionError(absl::StrFormat(
          "takeoff: the vehicle is already moving at %.2f m/s", speed));
    }
    const Eigen::Vector3d target =
        world_->state().position_m - Eigen::Vector3d(0, 0, kTakeoffAimM);
    return DoFlyPath("takeoff", {target}, kTakeoffSpeedMps, config_.cruise_accel_mps2);
  });
}

absl::Status Drone::Land() {
  return Record("land", "", [&]() -> absl::Status {
    if (landed()) {
      armed_ = false;
      return absl::OkStatus();
    }
    return DoLand("land");
  });
}

absl::Status Drone::GoHome() {
  return Record("go_home", "", [&]() -> absl::Status {
    const v1::State& home = config_.start;
    if (config_.start_airborne) {
      return DoFlyPath("go_home", {Eigen::Vector3d(home.x(), home.y(), home.z())},
                       kCruiseSpeedMps, config_.cruise_accel_mps2);
    }
    // Home is on the ground: fly over it at the current altitude, then land there.
    const double z = std::min(world_->state().position_m.z(), world_->GroundRestZ() - 1.0);
    if (absl::Status s = DoFlyPath("go_home", {Eigen::Vector3d(home.x(), home.y(), z)},
                                   kCruiseSpeedMps, config_.cruise_accel_mps2);
        !s.ok()) {
      return s;
    }
    return DoLand("go_home");
  });
}

absl::Status Drone::FlyTo(const Point& target, double speed_mps) {
  std::string args = FormatPoint(target);
  if (speed_mps != kCruiseSpeedMps) absl::StrAppend(&args, ", ", FormatNumber(speed_mps));
  return Record("fly_to", std::move(args), [&]() -> absl::Status {
    if (absl::Status s = ValidTarget("fly_to", "point", target, world_->GroundRestZ()); !s.ok()) {
      return s;
    }
    if (absl::Status s =
            ValidSpeed("fly_to", speed_mps, config_.limits.max_horizontal_speed_mps);
        !s.ok()) {
      return s;
    }
    return DoFlyPath("fly_to", {ToVec(target)}, speed_mps, config_.cruise_accel_mps2);
  });
}

absl::Status Drone::FlyPath(const std::vector<Point>& points, double speed_mps) {
  std::vector<std::string> parts;
  for (const Point& p : points) parts.push_back(FormatPoint(p));
  std::string args = absl::StrCat("[", absl::StrJoin(parts, ", "), "]");
  if (speed_mps != kCruiseSpeedMps) absl::StrAppend(&args, ", ", FormatNumber(speed_mps));
  return Record("fly_path", std::move(args), [&]() -> absl::Status {
    if (points.empty()) {
      return absl::InvalidArgumentError("fly_path: points must hold at least one [x, y, z]");
    }
    std::vector<Eigen::Vector3d> path;
    for (size_t i = 0; i < points.size(); ++i) {
      if (absl::Status s = ValidTarget("fly_path", absl::StrFormat("points[%d]", i), points[i],
                                       world_->GroundRestZ());
          !s.ok()) {
        return s;
      }
      path.push_back(ToVec(points[i]));
    }
    if (absl::Status s =
            ValidSpeed("fly_path", speed_mps, config_.limits.max_horizontal_speed_mps);
        !s.ok()) {
      return s;
    }
    return DoFlyPath("fly_path", std::move(path), speed_mps, config_.cruise_accel_mps2);
  });
}

absl::Status Drone::SetYaw(double yaw_deg) {
  return Record("set_yaw", FormatNumber(yaw_deg), [&]() -> absl::Status {
    if (absl::Status s = FiniteNumber("set_yaw", "yaw", yaw_deg); !s.ok()) return s;
    if (std::abs(yaw_deg) > 1e6) {
      return absl::InvalidArgumentError(
          absl::StrFormat("set_yaw: yaw = %g degrees is absurd (|yaw| > 1e6)", yaw_deg));
    }
    const double actual = physics::YawDegrees(world_->state().orientation);
    return DoTurnTo("set_yaw", control::ShortestTurnDeg(actual, yaw_deg), config_.turn_rate_dps,
                    config_.turn_accel_dps2, /*settle=*/true);
  });
}

absl::StatusOr<double> Drone::GetYaw() {
  double yaw = 0;
  absl::Status s = Record("get_yaw", "", [&] {
    yaw = trace_.calls(trace_.calls_size() - 1).before().yaw();
    return absl::OkStatus();
  });
  if (!s.ok()) return s;
  return yaw;
}

absl::Status Drone::RotateYaw(double yaw_rate_dps, double duration_s) {
  std::string args = FormatNumber(yaw_rate_dps);
  if (duration_s != 1.0) absl::StrAppend(&args, ", ", FormatNumber(duration_s));
  return Record("rotate_yaw", std::move(args), [&]() -> absl::Status {
    if (absl::Status s = FiniteNumber("rotate_yaw", "yaw_rate", yaw_rate_dps); !s.ok()) return s;
    if (std::abs(yaw_rate_dps) > config_.limits.max_yaw_rate_dps) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "rotate_yaw: yaw_rate %g deg/s exceeds the vehicle limit of %g deg/s", yaw_rate_dps,
          config_.limits.max_yaw_rate_dps));
    }
    if (absl::Status s = ValidDuration("rotate_yaw", duration_s); !s.ok()) return s;
    if (yaw_rate_dps == 0) return DoVelocity("rotate_yaw", Eigen::Vector3d::Zero(), duration_s);
    // A rate held for the duration: a yaw ramp with (practically) instant rate steps.
    return DoTurnTo("rotate_yaw", yaw_rate_dps * duration_s, std::abs(yaw_rate_dps), 1e6,
                    /*settle=*/false);
  });
}

absl::StatusOr<Point> Drone::GetDronePosition() {
  Point p{};
  absl::Status s = Record("get_drone_position", "", [&] {
    const v1::State& o = trace_.calls(trace_.calls_size() - 1).before();
    p = {o.x(), o.y(), o.z()};
    return absl::OkStatus();
  });
  if (!s.ok()) return s;
  return p;
}

absl::StatusOr<v1::State> Drone::GetState() {
  v1::State state;
  absl::Status s = Record("get_state", "", [&] {
    state = trace_.calls(trace_.calls_size() - 1).before();
    return absl::OkStatus();
  });
  if (!s.ok()) return s;
  return state;
}

absl::StatusOr<Point> Drone::GetPosition(absl::string_view object_name) {
  Point p{};
  absl::Status s = Record("get_position", SkillValue::String(std::string(object_name)).Repr(),
                          [&]() -> absl::Status {
                            std::vector<std::string> known;
                            for (const v1::SceneObject& o : config_.scene) {
                              if (o.name() == object_name) {
                                p = {o.position().x(), o.position().y(), o.position().z()};
                                return absl::OkStatus();
                              }
                              known.push_back(o.name());
                            }
                            return absl::NotFoundError(absl::StrFormat(
                                "get_position: no object named '%s' in the scene (known: %s)",
                                object_name, known.empty() ? "none" : absl::StrJoin(known, ", ")));
                          });
  if (!s.ok()) return s;
  return p;
}

absl::Status Drone::MoveVelocityBody(const Point& v, double duration_s) {
  return Record("move_velocity_body",
                absl::StrCat(FormatPoint(v), ", ", FormatNumber(duration_s)),
                [&]() -> absl::Status {
                  for (int i = 0; i < 3; ++i) {
                    if (absl::Status s = FiniteNumber("move_velocity_body",
                                                      absl::StrFormat("velocity[%d]", i), v[i]);
                        !s.ok()) {
                      return s;
                    }
                  }
                  if (absl::Status s = ValidDuration("move_velocity_body", duration_s); !s.ok()) {
                    return s;
                  }
                  // Body frame as AirSim's moveByVelocityBodyFrame: rotated by heading only.
                  const double yaw =
                      physics::YawDegrees(world_->state().orientation) * kDegToRad;
                  const Eigen::Vector3d world_v(std::cos(yaw) * v[0] - std::sin(yaw) * v[1],
                                                std::sin(yaw) * v[0] + std::cos(yaw) * v[1],
                                                v[2]);
                  if (world_v.head<2>().norm() > config_.limits.max_horizontal_speed_mps ||
                      std::abs(world_v.z()) > config_.limits.max_vertical_speed_mps) {
                    return absl::InvalidArgumentError(absl::StrFormat(
                        "move_velocity_body: velocity %s exceeds the vehicle limits (%g m/s "
                        "horizontal, %g m/s vertical)",
                        FormatPoint(v), config_.limits.max_horizontal_speed_mps,
                        config_.limits.max_vertical_speed_mps));
                  }
                  return DoVelocity("move_velocity_body", world_v, duration_s);
                });
}

absl::Status Drone::MoveVelocity(double vx, double vy, double vz, double duration_s) {
  std::string args = absl::StrCat(FormatNumber(vx), ", ", FormatNumber(vy), ", ",
                                  FormatNumber(vz));
  if (duration_s != 0.2) absl::StrAppend(&args, ", ", FormatNumber(duration_s));
  return Record("move_velocity", std::move(args), [&]() -> absl::Status {
    for (auto [v, name] : {std::pair{vx, "vx"}, {vy, "vy"}, {vz, "vz"}}) {
      if (absl::Status s = FiniteNumber("move_velocity", name, v); !s.ok()) return s;
    }
    if (absl::Status s = ValidDuration("move_velocity", duration_s); !s.ok()) return s;
    if (std::hypot(vx, vy) > config_.limits.max_horizontal_speed_mps ||
        std::abs(vz) > config_.limits.max_vertical_speed_mps) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "move_velocity: (vx, vy, vz) = (%g, %g, %g) exceeds the vehicle limits (%g m/s "
          "horizontal, %g m/s vertical)",
          vx, vy, vz, config_.limits.max_horizontal_speed_mps,
          config_.limits.max_vertical_speed_mps));
    }
    return DoVelocity("move_velocity", Eigen::Vector3d(vx, vy, vz), duration_s);
  });
}

absl::StatusOr<double> Drone::GetDistance() {
  double d = 0;
  absl::Status s = Record("get_distance", "", [&] {
    d = world_->RangeDown(kRangeMaxM);
    return absl::OkStatus();
  });
  if (!s.ok()) return s;
  return d;
}

absl::StatusOr<int> Drone::LandStatus() {
  int status = 0;
  absl::Status s = Record("land_status", "", [&] {
    status = landed() ? 0 : 1;
    return absl::OkStatus();
  });
  if (!s.ok()) return s;
  return status;
}

absl::StatusOr<bool> Drone::GetCollision() {
  bool collided = false;
  absl::Status s = Record("get_collision", "", [&] {
    collided = world_->collided();
    return absl::OkStatus();
  });
  if (!s.ok()) return s;
  return collided;
}

absl::Status Drone::Reset() {
  return Record("reset", "", [&] {
    PlaceAtStart();
    return absl::OkStatus();
  });
}

// --- Generic dispatch -------------------------------------------------------------------------

absl::StatusOr<SkillValue> Drone::Call(
    absl::string_view name, const std::vector<SkillValue>& positional,
    const std::vector<std::pair<std::string, SkillValue>>& keyword, const CallSite& site) {
  const SkillSignature* sig = FindSkill(name);
  if (sig == nullptr) return UnknownSkillError(name);
  absl::StatusOr<std::vector<const SkillValue*>> bound_or =
      BindArguments(name, *sig, positional, keyword);
  if (!bound_or.ok()) return bound_or.status();
  const std::vector<const SkillValue*>& bound = *bound_or;
  auto number = [&](size_t i, double fallback) -> absl::StatusOr<double> {
    if (bound[i] == nullptr) return fallback;
    return AsNumber(name, sig->params[i], *bound[i]);
  };

  const std::string args_text = ArgsText(site, positional, keyword);
  const int first_new_call = trace_.calls_size();
  auto finish = [&](absl::Status status, SkillValue value) -> absl::StatusOr<SkillValue> {
    for (int i = first_new_call; i < trace_.calls_size(); ++i) {
      trace_.mutable_calls(i)->set_args(args_text);
      trace_.mutable_calls(i)->set_line(site.line);
    }
    if (!status.ok()) return status;
    return value;
  };
  // A conversion error is recorded as a failed call too, so the trace shows what the script tried.
  auto fail = [&](absl::Status status) -> absl::StatusOr<SkillValue> {
    absl::Status s = Record(name, args_text, [&] { return status; });
    return finish(s, SkillValue());
  };

  const absl::string_view k = sig->name;
  if (k == "takeoff") return finish(Takeoff(), {});
  if (k == "land") return finish(Land(), {});
  if (k == "go_home") return finish(GoHome(), {});
  if (k == "reset") return finish(Reset(), {});
  if (k == "fly_to") {
    absl::StatusOr<Point> p = AsPoint(name, "point", *bound[0]);
    if (!p.ok()) return fail(p.status());
    absl::StatusOr<double> speed = number(1, kCruiseSpeedMps);
    if (!speed.ok()) return fail(speed.status());
    return finish(FlyTo(*p, *speed), {});
  }
  if (k == "fly_path") {
    absl::StatusOr<std::vector<Point>> points = AsPointList(name, *bound[0]);
    if (!points.ok()) return fail(points.status());
    absl::StatusOr<double> speed = number(1, kCruiseSpeedMps);
    if (!speed.ok()) return fail(speed.status());
    return finish(FlyPath(*points, *speed), {});
  }
  if (k == "set_yaw") {
    absl::StatusOr<double> yaw = number(0, 0);
    if (!yaw.ok()) return fail(yaw.status());
    return finish(SetYaw(*yaw), {});
  }
  if (k == "get_yaw") {
    absl::StatusOr<double> yaw = GetYaw();
    return finish(yaw.status(), yaw.ok() ? SkillValue::Number(*yaw) : SkillValue());
  }
  if (k == "rotate_yaw") {
    absl::StatusOr<double> rate = number(0, 0);
    if (!rate.ok()) return fail(rate.status());
    absl::StatusOr<double> duration = number(1, 1.0);
    if (!duration.ok()) return fail(duration.status());
    return finish(RotateYaw(*rate, *duration), {});
  }
  if (k == "get_drone_position") {
    absl::StatusOr<Point> p = GetDronePosition();
    return finish(p.status(), p.ok() ? SkillValue::Numbers({(*p)[0], (*p)[1], (*p)[2]})
                                     : SkillValue());
  }
  if (k == "get_state") {
    absl::StatusOr<v1::State> s = GetState();
    return finish(s.status(), s.ok() ? SkillValue::Numbers({s->x(), s->y(), s->z(), s->yaw()})
                                     : SkillValue());
  }
  if (k == "get_position") {
    const SkillValue& v = *bound[0];
    if (v.kind() != SkillValue::Kind::kString) {
      return fail(absl::InvalidArgumentError(absl::StrFormat(
          "get_position: argument 'object_name' must be a string, got %s %s", v.TypeName(),
          v.Repr())));
    }
    absl::StatusOr<Point> p = GetPosition(v.string());
    return finish(p.status(), p.ok() ? SkillValue::Numbers({(*p)[0], (*p)[1], (*p)[2]})
                                     : SkillValue());
  }
  if (k == "move_velocity_body") {
    absl::StatusOr<Point> v = AsPoint(name, "velocity", *bound[0]);
    if (!v.ok()) return fail(v.status());
    absl::StatusOr<double> duration = number(1, 0);
    if (!duration.ok()) return fail(duration.status());
    return finish(MoveVelocityBody(*v, *duration), {});
  }
  if (k == "move_velocity") {
    double v[4];
    for (size_t i = 0; i < 4; ++i) {
      absl::StatusOr<double> x = number(i, 0.2);
      if (!x.ok()) return fail(x.status());
      v[i] = *x;
    }
    return finish(MoveVelocity(v[0], v[1], v[2], v[3]), {});
  }
  if (k == "get_distance") {
    absl::StatusOr<double> d = GetDistance();
    return finish(d.status(), d.ok() ? SkillValue::Number(*d) : SkillValue());
  }
  if (k == "land_status") {
    absl::StatusOr<int> l = LandStatus();
    return finish(l.status(), l.ok() ? SkillValue::Number(*l) : SkillValue());
  }
  if (k == "get_collision") {
    absl::StatusOr<bool> c = GetCollision();
    return finish(c.status(), c.ok() ? SkillValue::Bool(*c) : SkillValue());
  }
  return absl::InternalError(absl::StrCat("skill '", name, "' is in the table but not bound"));
}

}  // namespace uavfarm::skills
