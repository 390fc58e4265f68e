// Real-time factor of the simulator (simulated seconds per wall second, one thread).
//
// BM_BareBulletLoop is the floor any Bullet-based simulator pays: one rigid body over the same
// static ground box as physics::World, the same 3 ms step, a constant force, no controller, no
// rotors, no recording. BM_AdvancedOracleFlights is the full stack: the 20 advanced CLGSCE tasks'
// ground truth flown through the skill API (trajectory, cascaded controller, motor lag, drag,
// Bullet, trace recording). Both report `sim_s_per_wall_s` as a rate counter.
#include <memory>
#include <string>

#include "benchmark/benchmark.h"
#include "btBulletDynamicsCommon.h"
#include "datasets/clgsce.h"
#include "sim_worker/oracle/oracle.h"

namespace {

constexpr double kStepS = 0.003;

void BM_BareBulletLoop(benchmark::State& state) {
  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher(&config);
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  btDiscreteDynamicsWorld world(&dispatcher, &broadphase, &solver, &config);
  world.setGravity(btVector3(0, 0, 9.80665));
  btBoxShape ground_shape(btVector3(20000, 20000, 1));
  btRigidBody ground(btRigidBody::btRigidBodyConstructionInfo(0, nullptr, &ground_shape));
  btTransform ground_pose;
  ground_pose.setIdentity();
  ground_pose.setOrigin(btVector3(0, 0, 1));
  ground.setWorldTransform(ground_pose);
  world.addRigidBody(&ground);
  btBoxShape body_shape(btVector3(0.09, 0.055, 0.02));
  btRigidBody body(btRigidBody::btRigidBodyConstructionInfo(
      1.0, nullptr, &body_shape, btVector3(0.0067, 0.0080, 0.0143)));
  btTransform pose;
  pose.setIdentity();
  pose.setOrigin(btVector3(0, 0, -10));
  body.setWorldTransform(pose);
  body.setActivationState(DISABLE_DEACTIVATION);
  world.addRigidBody(&body);
  const int steps_per_iteration = 1000;
  for (auto _ : state) {
    for (int i = 0; i < steps_per_iteration; ++i) {
      body.applyCentralForce(btVector3(0, 0, -9.80665));
      world.stepSimulation(kStepS, 0);
    }
    benchmark::DoNotOptimize(body.getWorldTransform().getOrigin().z());
  }
  state.counters["sim_s_per_wall_s"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * steps_per_iteration * kStepS,
      benchmark::Counter::kIsRate);
  world.removeRigidBody(&body);
  world.removeRigidBody(&ground);
}
BENCHMARK(BM_BareBulletLoop)->Unit(benchmark::kMillisecond);

void OracleFlights(benchmark::State& state, const char* noise) {
  absl::StatusOr<uavfarm::v1::Suite> suite =
      uavfarm::datasets::LoadClgsceSuite(UAVFARM_CLGSCE_DIR, "advanced");
  if (!suite.ok()) {
    state.SkipWithError(std::string(suite.status().message()).c_str());
    return;
  }
  uavfarm::v1::SimSettings settings;
  settings.set_noise_profile(noise);
  double sim_seconds = 0;
  for (auto _ : state) {
    for (const uavfarm::v1::Task& task : suite->tasks()) {
      absl::StatusOr<uavfarm::v1::Trace> trace = uavfarm::skills::FlyGroundTruth(task, settings);
      if (!trace.ok()) {
        state.SkipWithError(std::string(trace.status().message()).c_str());
        return;
      }
      sim_seconds += trace->sim_time_s();
    }
  }
  state.counters["sim_s_per_wall_s"] =
      benchmark::Counter(sim_seconds, benchmark::Counter::kIsRate);
  state.counters["sim_s_per_pass"] = sim_seconds / static_cast<double>(state.iterations());
}

void BM_AdvancedOracleFlights(benchmark::State& state) { OracleFlights(state, "off"); }
BENCHMARK(BM_AdvancedOracleFlights)->Unit(benchmark::kMillisecond);

void BM_AdvancedOracleFlightsNoisy(benchmark::State& state) {
  OracleFlights(state, "airsim-like");
}
BENCHMARK(BM_AdvancedOracleFlightsNoisy)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
