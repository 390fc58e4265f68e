// The physical world of one vehicle: a Bullet rigid-body world with a ground, the scene's
// obstacles and one multirotor driven by its rotors.
//
// Frames: Bullet is frame-agnostic, so the world runs directly in NED (x north, y east, z down,
// gravity +z) and the body in FRD; the only conversion is at TrueState(), which turns the
// orientation into a yaw in degrees [0, 360), clockwise from north. Each Step() advances one
// fixed physics step: the four control signals (0..1) pass a first-order motor lag, each rotor
// pushes along body -z at its arm position and adds its reaction torque, quadratic face drag acts
// on the body box, then Bullet integrates and resolves contacts. Deterministic: no clock, no
// threads, no randomness.
#ifndef UAVFARM_SIM_WORKER_PHYSICS_WORLD_H_
#define UAVFARM_SIM_WORKER_PHYSICS_WORLD_H_

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "Eigen/Core"
#include "Eigen/Geometry"
#include "absl/status/statusor.h"
#include "sim_worker/physics/vehicle_profile.h"
#include "uavfarm/v1/task.pb.h"

namespace uavfarm::physics {

struct RigidBodyState {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();      // NED world.
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // Body FRD -> NED.
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // The same, as a matrix.
  Eigen::Vector3d velocity_mps = Eigen::Vector3d::Zero();    // NED world.
  Eigen::Vector3d angular_velocity_rps = Eigen::Vector3d::Zero();  // Body FRD.
};

// Per-rotor control signal in [0, 1]; thrust is linear in the (lagged) signal, as in AirSim.
using MotorCommands = std::array<double, 4>;

struct WorldOptions {
  double physics_step_s = 0.003;           // AirSim's default physics step.
  std::vector<v1::SceneObject> scene;      // Objects with radius and height become cylinders.
  double gravity_mps2 = 9.80665;
  double air_density_kgm3 = 1.225;
  // Ground contact faster than this (m/s, along the contact normal) counts as a collision.
  double crash_speed_mps = 1.0;
};

// Heading in degrees [0, 360), clockwise from north, of a body->NED orientation.
double YawDegrees(const Eigen::Quaterniond& orientation);

class World {
 public:
  // Fails with InvalidArgument on a bad profile, step or scene object (naming it).
  static absl::StatusOr<std::unique_ptr<World>> Create(const VehicleProfile& profile,
                                                       const WorldOptions& options);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  // Teleports the vehicle to `position_m` with `yaw_rad`, at rest, rotors at `motor_signal`
  // (use HoverSignal() for a vehicle that starts airborne). Clears the collision flag.
  void Reset(const Eigen::Vector3d& position_m, double yaw_rad, double motor_signal);

  // Advances one physics step with the given control signals (clamped to [0, 1]).
  void Step(const MotorCommands& commands);

  const RigidBodyState& state() const { return state_; }
  // True state as the API sees it: NED metres, yaw degrees [0, 360).
  v1::State TrueState() const;
  // Simulated time since Create: a step count times the step, so it never drifts.
  double time_s() const { return steps_ * options_.physics_step_s; }
  uint64_t steps() const { return steps_; }
  double step_s() const { return options_.physics_step_s; }
  const VehicleProfile& profile() const { return profile_; }
  const MotorCommands& motor_signals() const { return filtered_; }

  // Control signal per rotor that balances gravity.
  double HoverSignal() const;
  // z of the centre of mass when the vehicle rests on flat ground.
  double GroundRestZ() const { return -0.5 * profile_.body_box_m.z(); }

  bool touching_ground() const { return touching_ground_; }
  // Sticky since the last Reset/ClearCollision: hit an obstacle, or the ground too fast.
  bool collided() const { return collided_; }
  void ClearCollision() { collided_ = false; }

  // Distance from the body's centre straight down (world +z) to the first surface, up to
  // `max_range_m`; returns max_range_m when nothing is in range.
  double RangeDown(double max_range_m) const;

 private:
  struct Bullet;
  World(const VehicleProfile& profile, const WorldOptions& options);
  void ReadState();
  void UpdateContacts(double approach_speed_mps);

  VehicleProfile profile_;
  WorldOptions options_;
  std::unique_ptr<Bullet> bt_;
  RigidBodyState state_;
  MotorCommands filtered_{};
  double motor_alpha_ = 1;  // Exact discretisation of the motor lag for one step.
  uint64_t steps_ = 0;
  bool touching_ground_ = false;
  bool collided_ = false;
  // Drag faces in body FRD: centre, outward normal, drag factor (area * Cd / 2).
  struct DragFace {
    Eigen::Vector3d centre, normal;
    double factor;
  };
  std::array<DragFace, 6> faces_;
};

}  // namespace uavfarm::physics

#endif  // UAVFARM_SIM_WORKER_PHYSICS_WORLD_H_
