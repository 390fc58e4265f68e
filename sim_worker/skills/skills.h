// The `aw` skill API: one simulated vehicle and the skills of the paper's AirSim wrapper.
//
// A Drone owns a physics World and a FlightController and advances them only inside skill calls:
// every skill blocks in *simulated* time until it has finished (or its own simulated-time
// timeout passes), so a script runs as fast as the CPU allows and always the same way. Every call
// is recorded as a v1::SkillCall (name, argument text, observed state before and after, times,
// error) and the observed state is sampled every `trace_sample_period_s` into a v1::TraceSample
// list; Trace() returns both. Observed = true state + the settings' sensor noise, seeded.
//
// Skills, as the interpreter binds them (`aw.<name>(...)`), with Python-facing types:
//
//   name               parameters                      returns   semantics
//   takeoff            ()                              None      arm, climb 1.5 m at 0.5 m/s
//   land               ()                              None      descend to touchdown, disarm
//   go_home            ()                              None      fly to the start position
//   fly_to             (point[, speed=2])              None      straight line at `speed`, settle
//   fly_path           (points[, speed=2])             None      polyline through points, settle
//   set_yaw            (yaw)                           None      absolute heading, short way
//   get_yaw            ()                              float     heading in [0, 360)
//   rotate_yaw         (yaw_rate[, duration=1])        None      turn at deg/s for `duration` s
//   get_drone_position ()                              [x,y,z]   observed NED position
//   get_state          ()                              [x,y,z,yaw] observed state
//   get_position       (object_name)                   [x,y,z]   a scene object's position
//   move_velocity_body (velocity, duration)            None      [fwd,right,down] m/s, yaw frame
//   move_velocity      (vx, vy, vz[, duration=0.2])    None      NED velocity for `duration` s
//   get_distance       ()                              float     downward range (max 40 m)
//   land_status        ()                              float     0 landed, 1 flying (AirSim)
//   get_collision      ()                              bool      collided since start/reset
//   reset              ()                              None      back to the start state
//
// Points are [x, y, z] in NED metres; yaw in degrees, clockwise from north. Motion skills return
// only once settled (|position error| < 5 mm, speed < 0.02 m/s, |yaw error| < 0.5°, yaw rate
// < 2°/s), so a fly_to's recorded transition is the commanded one within 5 mm, except the timed
// velocity/rate skills, which return after their duration as AirSim does and then brake to a
// hover. The take-off climbs what the published ground truth records for AirSim's takeoff
// (1.5 m), never less (see kTakeoffAimM). Errors (absl::Status) name the skill and the bad argument:
// InvalidArgument for NaN/inf, out-of-range or mistyped arguments, NotFound for unknown objects
// or skills, FailedPrecondition for a takeoff while moving, DeadlineExceeded when a skill's
// simulated-time timeout passes, ResourceExhausted when the settings' simulated-time budget is
// spent. A failed call is still recorded, with its error.
#ifndef UAVFARM_SIM_WORKER_SKILLS_SKILLS_H_
#define UAVFARM_SIM_WORKER_SKILLS_SKILLS_H_

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "absl/functional/function_ref.h"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "sim_worker/control/flight_controller.h"
#include "sim_worker/control/trajectory.h"
#include "sim_worker/physics/noise.h"
#include "sim_worker/physics/world.h"
#include "sim_worker/skills/skill_value.h"
#include "uavfarm/v1/sim.pb.h"
#include "uavfarm/v1/task.pb.h"

namespace uavfarm::skills {

using Point = std::array<double, 3>;  // NED metres.

// One parameter of a skill, for binding and for error messages.
struct SkillParam {
  const char* name;
  // "number", "point" ([x, y, z]), "points" (list of points), "vector3" (3 numbers), "string".
  const char* type;
  bool optional = false;
};

struct SkillSignature {
  const char* name;
  std::vector<SkillParam> params;
  const char* returns;  // "None", "float", "bool", "list".
};

// Every skill the Drone offers, in the table order above.
const std::vector<SkillSignature>& SkillTable();
// The signature named `name`, or nullptr.
const SkillSignature* FindSkill(absl::string_view name);

// Constants of the wrapper's semantics, for tests and documentation.
inline constexpr double kCruiseSpeedMps = 2.0;       // fly_to / fly_path / go_home default.
inline constexpr double kMaxTargetM = 10000.0;       // Farther targets are errors.
// Settle criterion of the motion skills (true state; see Drone::Settled).
inline constexpr double kSettlePositionM = 0.005;
inline constexpr double kSettleSpeedMps = 0.02;
// The climb of takeoff(): the take-off row of the published advanced ground truth (dz = -1.5,
// from the authors' AirSim flights; AirSim's takeoffAsync aims at takeoff_z = -2 m but returns
// short of it). The skill aims one settle tolerance higher, so the recorded climb is in
// [1.5, 1.51) m and never under 1.5 m: the published renderers print "Take off." only for a
// climb that Python's round() makes 2 m, which 1.5 is and 1.499 is not.
inline constexpr double kTakeoffClimbM = 1.5;
inline constexpr double kTakeoffAimM = kTakeoffClimbM + kSettlePositionM;
inline constexpr double kTakeoffSpeedMps = 0.5;      // AirSim takeoff velocity.
inline constexpr double kSettleYawDeg = 0.5;
inline constexpr double kSettleYawRateDps = 2.0;
inline constexpr double kRangeMaxM = 40.0;           // AirSim distance sensor default.
inline constexpr double kDefaultSimBudgetS = 900.0;  // When SimSettings.max_sim_time_s is 0.

struct DroneConfig {
  v1::SimSettings settings;
  v1::State start;              // Position and heading at creation and after reset().
  bool start_airborne = true;   // Hovering at `start`; else resting on the ground below it.
  std::vector<v1::SceneObject> scene;
  double trace_sample_period_s = 0.1;
  control::ControlLimits limits;
  control::ControlGains gains;
  double cruise_accel_mps2 = 3.0;      // Ramps of fly_to / fly_path.
  double turn_rate_dps = 60.0;         // set_yaw cruise rate.
  double turn_accel_dps2 = 180.0;
  // Jerk-limiting windows of the reference ramps (see control::SpeedProfile).
  double move_smoothing_s = 0.3;
  double turn_smoothing_s = 0.2;
};

// Where a call came from, for the record: the script's text of the arguments and its line.
struct CallSite {
  std::string args_text;  // Empty: the Repr() of the arguments.
  int line = 0;
};

class Drone {
 public:
  // InvalidArgument for unknown profiles, bad steps or a start state that is not finite,
  // beyond 10 km or under the ground.
  static absl::StatusOr<std::unique_ptr<Drone>> Create(DroneConfig config);
  static absl::StatusOr<std::unique_ptr<Drone>> Create(const v1::SimSettings& settings,
                                                       const v1::State& start,
                                                       bool start_airborne,
                                                       std::vector<v1::SceneObject> scene = {});

  // Skills (see the table above).
  absl::Status Takeoff();
  absl::Status Land();
  absl::Status GoHome();
  absl::Status FlyTo(const Point& target, double speed_mps = kCruiseSpeedMps);
  absl::Status FlyPath(const std::vector<Point>& points, double speed_mps = kCruiseSpeedMps);
  absl::Status SetYaw(double yaw_deg);
  absl::StatusOr<double> GetYaw();
  absl::Status RotateYaw(double yaw_rate_dps, double duration_s = 1.0);
  absl::StatusOr<Point> GetDronePosition();
  absl::StatusOr<v1::State> GetState();
  absl::StatusOr<Point> GetPosition(absl::string_view object_name);
  absl::Status MoveVelocityBody(const Point& velocity_frd_mps, double duration_s);
  absl::Status MoveVelocity(double vx, double vy, double vz, double duration_s = 0.2);
  absl::StatusOr<double> GetDistance();
  absl::StatusOr<int> LandStatus();
  absl::StatusOr<bool> GetCollision();
  absl::Status Reset();

  // Generic entry for the interpreter: binds positional then keyword arguments to the skill's
  // parameters (TypeError-like InvalidArgument on a mismatch) and returns its value (None for
  // the motion skills). NotFound for an unknown skill name.
  absl::StatusOr<SkillValue> Call(
      absl::string_view name, const std::vector<SkillValue>& positional,
      const std::vector<std::pair<std::string, SkillValue>>& keyword = {},
      const CallSite& site = {});

  // Everything recorded so far (calls, samples, simulated time, collision flag).
  v1::Trace Trace() const;
  const v1::Trace& trace() const { return trace_; }

  // Introspection for tests and tools (true, noise-free values).
  const physics::World& world() const { return *world_; }
  v1::State TrueState() const { return world_->TrueState(); }
  double sim_time_s() const { return world_->time_s(); }
  bool landed() const;

 private:
  explicit Drone(DroneConfig config);
  absl::Status Init();
  // Puts the vehicle at the configured start (hovering or on the ground), guidance cleared.
  void PlaceAtStart();

  // Records one call around `body`: observes before, runs, observes after.
  absl::Status Record(absl::string_view name, std::string args_text,
                      absl::FunctionRef<absl::Status()> body);
  // One observation of the state for a skill call (call noise stream).
  v1::State Observe();

  // Steps physics and control until `done()` is true, the skill's `timeout_s` passes
  // (DeadlineExceeded naming `what`) or the budget is spent (ResourceExhausted).
  absl::Status Advance(absl::string_view what, double timeout_s, absl::FunctionRef<bool()> done);
  void StepOnce();
  control::Setpoint CurrentSetpoint();
  bool Settled(const Eigen::Vector3d& target, double yaw_deg) const;

  absl::Status DoFlyPath(absl::string_view what, std::vector<Eigen::Vector3d> points,
                         double speed_mps, double accel_mps2);
  absl::Status DoTurnTo(absl::string_view what, double delta_deg, double rate_dps,
                        double accel_dps2, bool settle);
  absl::Status DoVelocity(absl::string_view what, const Eigen::Vector3d& velocity_ned,
                          double duration_s);
  // The landing both land() and a ground-start go_home() end with: descends from here on the
  // landing schedule until down (in contact, or resting on an object) and still, then disarms.
  absl::Status DoLand(absl::string_view what);
  void HoldHere();

  DroneConfig config_;
  physics::VehicleProfile profile_;
  std::unique_ptr<physics::World> world_;
  std::unique_ptr<control::FlightController> controller_;
  std::unique_ptr<physics::SensorNoise> call_noise_;
  std::unique_ptr<physics::SensorNoise> sample_noise_;
  double budget_s_ = kDefaultSimBudgetS;
  int steps_per_control_ = 1;
  int steps_per_sample_ = 1;
  double tilt_lead_s_ = 0;  // How early the horizontal acceleration is fed forward.

  // Guidance: what the controller is asked to do right now.
  bool armed_ = false;
  Eigen::Vector3d hold_position_ = Eigen::Vector3d::Zero();
  double hold_yaw_deg_ = 0;  // Unwrapped.
  std::optional<control::PathTrajectory> path_;
  uint64_t path_start_step_ = 0;
  std::optional<control::YawTrajectory> turn_;
  uint64_t turn_start_step_ = 0;
  std::optional<Eigen::Vector3d> velocity_command_;  // NED; nullopt: position control.
  bool braking_ = false;         // Velocity 0 until slow, then hold where it stopped.
  double descend_speed_mps_ = 0; // > 0 while landing.
  physics::MotorCommands commands_{};

  v1::Trace trace_;
  bool ever_collided_ = false;
};

}  // namespace uavfarm::skills

#endif  // UAVFARM_SIM_WORKER_SKILLS_SKILLS_H_
