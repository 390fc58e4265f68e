#include "sim_worker/physics/world.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_format.h"
#include "base/angles.h"
#include "btBulletDynamicsCommon.h"

namespace uavfarm::physics {
namespace {

// The ground is a static box whose top face is z = 0. A box (not btStaticPlaneShape) keeps its
// bounding box finite, so the broadphase reports no pair and the narrowphase costs nothing while
// the vehicle flies: that is most of the per-step cost of a one-body world.
constexpr double kGroundHalfExtentM = 20000;  // Beyond the skills' 10 km target limit.
constexpr double kGroundHalfThicknessM = 1;
// AirSim ignores face drag below this normal speed (FastPhysicsEngine kDragMinVelocity).
constexpr double kDragMinSpeedMps = 0.1;
// A manifold point this close (m) counts as touching.
constexpr double kContactDistanceM = 0.005;

btVector3 ToBt(const Eigen::Vector3d& v) { return btVector3(v.x(), v.y(), v.z()); }
Eigen::Vector3d ToEigen(const btVector3& v) { return Eigen::Vector3d(v.x(), v.y(), v.z()); }

}  // namespace

double YawDegrees(const Eigen::Quaterniond& q) {
  // Z-Y-X (yaw-pitch-roll) Euler yaw about NED +z (down): clockwise seen from above.
  const double yaw = std::atan2(2.0 * (q.w() * q.z() + q.x() * q.y()),
                                1.0 - 2.0 * (q.y() * q.y() + q.z() * q.z()));
  return base::WrapDeg360(yaw * 180.0 / M_PI);
}

// Bullet's default pools hold 4096 contact manifolds and 4096 collision algorithms (a few MB,
// touched page by page on every world creation); a world here has a ground, one body and a
// few obstacles. Past the pool Bullet allocates from the heap, so results do not depend on it.
namespace {

btDefaultCollisionConstructionInfo SmallPools() {
  btDefaultCollisionConstructionInfo info;
  info.m_defaultMaxPersistentManifoldPoolSize = 64;
  info.m_defaultMaxCollisionAlgorithmPoolSize = 64;
  return info;
}

}  // namespace

struct World::Bullet {
  btDefaultCollisionConfiguration config{SmallPools()};
  btCollisionDispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  btDiscreteDynamicsWorld world{&dispatcher, &broadphase, &solver, &config};
  btBoxShape ground_shape{btVector3(kGroundHalfExtentM, kGroundHalfExtentM,
                                    kGroundHalfThicknessM)};
  std::unique_ptr<btRigidBody> ground;
  std::unique_ptr<btBoxShape> body_shape;
  std::unique_ptr<btRigidBody> body;
  std::vector<std::unique_ptr<btCylinderShapeZ>> obstacle_shapes;
  std::vector<std::unique_ptr<btRigidBody>> obstacles;

  ~Bullet() {
    for (auto& o : obstacles) world.removeRigidBody(o.get());
    if (body) world.removeRigidBody(body.get());
    if (ground) world.removeRigidBody(ground.get());
  }
};

World::World(const VehicleProfile& profile, const WorldOptions& options)
    : profile_(profile), options_(options), bt_(std::make_unique<Bullet>()) {}

World::~World() = default;

absl::StatusOr<std::unique_ptr<World>> World::Create(const VehicleProfile& profile,
                                                     const WorldOptions& options) {
  if (absl::Status s = ValidateProfile(profile); !s.ok()) return s;
  if (!std::isfinite(options.physics_step_s) || options.physics_step_s <= 0 ||
      options.physics_step_s > 0.02) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "physics_step_s must be in (0, 0.02] s, got %g", options.physics_step_s));
  }
  if (!std::isfinite(options.gravity_mps2) || !std::isfinite(options.air_density_kgm3) ||
      options.air_density_kgm3 < 0) {
    return absl::InvalidArgumentError("gravity and air density must be finite, density >= 0");
  }
  std::unique_ptr<World> w(new World(profile, options));
  Bullet& bt = *w->bt_;
  bt.world.setGravity(btVector3(0, 0, options.gravity_mps2));

  btTransform ground_pose;
  ground_pose.setIdentity();
  ground_pose.setOrigin(btVector3(0, 0, kGroundHalfThicknessM));
  bt.ground = std::make_unique<btRigidBody>(
      btRigidBody::btRigidBodyConstructionInfo(0, nullptr, &bt.ground_shape));
  bt.ground->setWorldTransform(ground_pose);
  bt.ground->setFriction(1.0);
  bt.ground->setRestitution(1.0);
  bt.world.addRigidBody(bt.ground.get());

  for (size_t i = 0; i < options.scene.size(); ++i) {
    const v1::SceneObject& o = options.scene[i];
    const v1::State& p = o.position();
    if (!std::isfinite(p.x()) || !std::isfinite(p.y()) || !std::isfinite(p.z()) ||
        !std::isfinite(o.radius()) || !std::isfinite(o.height()) || o.radius() < 0 ||
        o.height() < 0) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "scene object %d ('%s'): position, radius and height must be finite and radius, "
          "height >= 0",
          i, o.name()));
    }
    if (o.radius() == 0 || o.height() == 0) continue;  // A point: named, but no collider.
    auto shape = std::make_unique<btCylinderShapeZ>(
        btVector3(o.radius(), o.radius(), 0.5 * o.height()));
    auto body = std::make_unique<btRigidBody>(
        btRigidBody::btRigidBodyConstructionInfo(0, nullptr, shape.get()));
    btTransform pose;
    pose.setIdentity();
    pose.setOrigin(btVector3(p.x(), p.y(), p.z()));  // Cylinder centred on the position.
    body->setWorldTransform(pose);
    body->setFriction(0.5);
    bt.world.addRigidBody(body.get());
    bt.obstacle_shapes.push_back(std::move(shape));
    bt.obstacles.push_back(std::move(body));
  }

  const Eigen::Vector3d half = 0.5 * profile.body_box_m;
  bt.body_shape = std::make_unique<btBoxShape>(ToBt(half));
  // Bullet's default 4 cm margin is as large as the box itself; keep contact geometry tight.
  bt.body_shape->setMargin(std::min(0.004, 0.25 * half.minCoeff()));
  btRigidBody::btRigidBodyConstructionInfo info(profile.mass_kg, nullptr, bt.body_shape.get(),
                                                ToBt(profile.inertia_kgm2));
  info.m_friction = profile.friction;
  info.m_restitution = profile.restitution;
  bt.body = std::make_unique<btRigidBody>(info);
  bt.body->setActivationState(DISABLE_DEACTIVATION);
  bt.world.addRigidBody(bt.body.get());

  // Drag faces as AirSim's MultiRotorPhysicsBody::createDragVertices.
  const Eigen::Vector3d& box = profile.body_box_m;
  const double cd_half = profile.linear_drag_coefficient / 2;
  const double front_back = box.y() * box.z() * cd_half;
  const double left_right = box.x() * box.z() * cd_half;
  const double top_bottom = box.x() * box.y() * cd_half;
  w->faces_ = {{
      {Eigen::Vector3d(half.x(), 0, 0), Eigen::Vector3d::UnitX(), front_back},
      {Eigen::Vector3d(-half.x(), 0, 0), -Eigen::Vector3d::UnitX(), front_back},
      {Eigen::Vector3d(0, half.y(), 0), Eigen::Vector3d::UnitY(), left_right},
      {Eigen::Vector3d(0, -half.y(), 0), -Eigen::Vector3d::UnitY(), left_right},
      {Eigen::Vector3d(0, 0, half.z()), Eigen::Vector3d::UnitZ(), top_bottom},
      {Eigen::Vector3d(0, 0, -half.z()), -Eigen::Vector3d::UnitZ(), top_bottom},
  }};
  w->motor_alpha_ = 1.0 - std::exp(-options.physics_step_s / profile.motor_time_constant_s);
  w->Reset(Eigen::Vector3d(0, 0, w->GroundRestZ()), 0, 0);
  return w;
}

double World::HoverSignal() const {
  return profile_.mass_kg * options_.gravity_mps2 / (4 * profile_.max_thrust_n);
}

void World::Reset(const Eigen::Vector3d& position_m, double yaw_rad, double motor_signal) {
  btRigidBody& body = *bt_->body;
  btTransform pose;
  pose.setIdentity();
  pose.setOrigin(ToBt(position_m));
  pose.setRotation(btQuaternion(btVector3(0, 0, 1), yaw_rad));
  body.setWorldTransform(pose);
  body.setInterpolationWorldTransform(pose);
  body.setLinearVelocity(btVector3(0, 0, 0));
  body.setAngularVelocity(btVector3(0, 0, 0));
  body.clearForces();
  filtered_.fill(std::clamp(motor_signal, 0.0, 1.0));
  collided_ = false;
  touching_ground_ = false;
  ReadState();
  // Let the broadphase see the teleport before the next contact query.
  bt_->world.updateSingleAabb(&body);
}

void World::ReadState() {
  const btRigidBody& body = *bt_->body;
  const btTransform& pose = body.getWorldTransform();
  const btQuaternion q = pose.getRotation();
  state_.position_m = ToEigen(pose.getOrigin());
  state_.orientation = Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z());
  const btMatrix3x3& basis = pose.getBasis();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) state_.rotation(r, c) = basis[r][c];
  }
  state_.velocity_mps = ToEigen(body.getLinearVelocity());
  state_.angular_velocity_rps = state_.rotation.transpose() * ToEigen(body.getAngularVelocity());
}

void World::Step(const MotorCommands& commands) {
  const Eigen::Matrix3d& rotation = state_.rotation;
  Eigen::Vector3d force_body = Eigen::Vector3d::Zero();
  Eigen::Vector3d torque_body = Eigen::Vector3d::Zero();
  const double torque_per_thrust = profile_.max_torque_nm / profile_.max_thrust_n;
  for (size_t i = 0; i < 4; ++i) {
    const double u = std::isfinite(commands[i]) ? std::clamp(commands[i], 0.0, 1.0) : 0.0;
    filtered_[i] += motor_alpha_ * (u - filtered_[i]);
    const double thrust = filtered_[i] * profile_.max_thrust_n;
    const Rotor& r = profile_.rotors[i];
    const Eigen::Vector3d f(0, 0, -thrust);
    force_body += f;
    torque_body += r.position_m.cross(f);
    torque_body.z() -= r.turning_direction * torque_per_thrust * thrust;
  }
  if (options_.air_density_kgm3 > 0) {
    const Eigen::Vector3d v_body = rotation.transpose() * state_.velocity_mps;
    for (const DragFace& face : faces_) {
      const Eigen::Vector3d v_face = v_body + state_.angular_velocity_rps.cross(face.centre);
      const double vn = face.normal.dot(v_face);
      if (vn > kDragMinSpeedMps) {
        const Eigen::Vector3d drag = -face.factor * options_.air_density_kgm3 * vn * vn *
                                     face.normal;
        force_body += drag;
        torque_body += face.centre.cross(drag);
      }
    }
  }
  btRigidBody& body = *bt_->body;
  body.applyCentralForce(ToBt(rotation * force_body));
  body.applyTorque(ToBt(rotation * torque_body));
  const double approach_speed = state_.velocity_mps.z();
  bt_->world.stepSimulation(options_.physics_step_s, 0);
  ++steps_;
  ReadState();
  UpdateContacts(approach_speed);
}

void World::UpdateContacts(double approach_speed_mps) {
  touching_ground_ = false;
  btCollisionDispatcher& dispatcher = bt_->dispatcher;
  const int manifolds = dispatcher.getNumManifolds();
  for (int m = 0; m < manifolds; ++m) {
    const btPersistentManifold* manifold = dispatcher.getManifoldByIndexInternal(m);
    const btCollisionObject* a = manifold->getBody0();
    const btCollisionObject* b = manifold->getBody1();
    const btCollisionObject* other = a == bt_->body.get() ? b : (b == bt_->body.get() ? a : nullptr);
    if (other == nullptr) continue;
    bool touching = false;
    for (int c = 0; c < manifold->getNumContacts(); ++c) {
      if (manifold->getContactPoint(c).getDistance() < kContactDistanceM) touching = true;
    }
    if (!touching) continue;
    if (other == bt_->ground.get()) {
      touching_ground_ = true;
      if (approach_speed_mps > options_.crash_speed_mps) collided_ = true;
    } else {
      collided_ = true;
    }
  }
}

v1::State World::TrueState() const {
  v1::State s;
  s.set_x(state_.position_m.x());
  s.set_y(state_.position_m.y());
  s.set_z(state_.position_m.z());
  s.set_yaw(YawDegrees(state_.orientation));
  return s;
}

double World::RangeDown(double max_range_m) const {
  const btVector3 from = ToBt(state_.position_m);
  const btVector3 to = from + btVector3(0, 0, max_range_m);
  // Skip the vehicle's own box by starting the ray just below it.
  const btVector3 start = from + btVector3(0, 0, 0.5 * profile_.body_box_m.z() + 1e-4);
  btCollisionWorld::ClosestRayResultCallback hit(start, to);
  bt_->world.rayTest(start, to, hit);
  if (!hit.hasHit()) return max_range_m;
  return std::min(max_range_m, hit.m_hitPointWorld.z() - from.z());
}

}  // namespace uavfarm::physics
