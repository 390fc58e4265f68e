#include "sim_worker/oracle/oracle.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_format.h"
#include "base/angles.h"
#include "base/hash.h"
#include "sim_worker/observe/segmentation.h"
#include "sim_worker/physics/noise.h"
#include "sim_worker/physics/world.h"
#include "sim_worker/skills/skills.h"

namespace uavfarm::skills {
namespace {

// Transitions smaller than this are treated as zero when deciding move vs turn.
constexpr double kZeroM = 1e-9;
constexpr double kZeroDeg = 1e-9;

}  // namespace

v1::State TaskStart(const v1::Task& task) {
  if (task.has_start()) return task.start();
  v1::State s;
  s.set_z(-10);
  return s;
}

uint64_t TaskSeed(uint64_t seed, const std::string& task_id) {
  return physics::DeriveSeed(seed, base::Fnv1a64(task_id));
}

absl::StatusOr<v1::Trace> FlyGroundTruth(const v1::Task& task, const v1::SimSettings& settings) {
  const v1::State start = TaskStart(task);
  std::vector<v1::SceneObject> scene(task.scene().begin(), task.scene().end());
  absl::StatusOr<std::unique_ptr<Drone>> drone =
      Drone::Create(settings, start, task.start_airborne(), std::move(scene));
  if (!drone.ok()) return drone.status();
  Drone& d = **drone;

  const v1::State placed = d.TrueState();
  Point position = {placed.x(), placed.y(), placed.z()};
  double yaw = start.yaw();
  for (int k = 0; k < task.ground_truth_size(); ++k) {
    const v1::Action& a = task.ground_truth(k);
    const bool moves = std::abs(a.dx()) > kZeroM || std::abs(a.dy()) > kZeroM ||
                       std::abs(a.dz()) > kZeroM;
    const bool turns = std::abs(a.dyaw()) > kZeroDeg;
    if (moves && turns) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "task %s: ground-truth transition %d both moves and turns; the oracle flies one "
          "skill per transition",
          task.id(), k + 1));
    }
    absl::Status s;
    if (k == 0 && a.dx() == 0 && a.dy() == 0 && a.dz() == -kTakeoffClimbM && a.dyaw() == 0) {
      position[2] -= kTakeoffClimbM;
      s = d.Takeoff();
    } else if (moves) {
      position = {position[0] + a.dx(), position[1] + a.dy(), position[2] + a.dz()};
      s = d.FlyTo(position);
    } else if (turns) {
      yaw = base::WrapDeg360(yaw + a.dyaw());
      s = d.SetYaw(yaw);
    }
    if (!s.ok()) {
      return absl::Status(s.code(), absl::StrFormat("task %s: transition %d: %s", task.id(),
                                                    k + 1, s.message()));
    }
  }
  return d.Trace();
}

TaskValidation ValidateTask(const v1::Task& task, const v1::SimSettings& settings,
                            const scoring::Preset& preset) {
  TaskValidation v;
  v.task_id = task.id();
  v1::SimSettings seeded = settings;
  seeded.set_seed(TaskSeed(settings.seed(), task.id()));
  absl::StatusOr<v1::Trace> trace = FlyGroundTruth(task, seeded);
  if (!trace.ok()) {
    v.flight = trace.status();
    v.match.expected = task.ground_truth_size();
    return v;
  }
  v.trace = *std::move(trace);
  v.detected = observe::DetectActions(v.trace, preset);
  const std::vector<v1::Action> truth(task.ground_truth().begin(), task.ground_truth().end());
  v.match = scoring::MatchActions(scoring::Matcher::kPositional,
                                  observe::Transitions(v.detected), truth, preset);
  for (size_t k = 0; k < truth.size() && k < v.detected.size(); ++k) {
    const v1::Action& d = v.detected[k].transition();
    v1::Action& e = v.errors.emplace_back();
    e.set_dx(std::abs(d.dx() - truth[k].dx()));
    e.set_dy(std::abs(d.dy() - truth[k].dy()));
    e.set_dz(std::abs(d.dz() - truth[k].dz()));
    e.set_dyaw(std::abs(scoring::WrapYawDeg(d.dyaw() - truth[k].dyaw())));
    v.worst_position_error_m = std::max({v.worst_position_error_m, e.dx(), e.dy(), e.dz()});
    v.worst_yaw_error_deg = std::max(v.worst_yaw_error_deg, e.dyaw());
  }
  return v;
}

SuiteValidation ValidateSuite(const v1::Suite& suite, const v1::SimSettings& settings,
                              const scoring::Preset& preset) {
  SuiteValidation out;
  for (const v1::Task& task : suite.tasks()) {
    out.tasks.push_back(ValidateTask(task, settings, preset));
    if (out.tasks.back().passed()) ++out.passed;
  }
  return out;
}

namespace {

MarginStats Summarize(std::vector<double> margins, double tolerance) {
  MarginStats m;
  m.pairs = static_cast<int>(margins.size());
  m.tolerance = tolerance;
  if (margins.empty()) return m;
  std::sort(margins.begin(), margins.end());
  const size_t n = margins.size();
  m.min = margins.front();
  m.max = margins.back();
  m.median = n % 2 == 1 ? margins[n / 2] : (margins[n / 2 - 1] + margins[n / 2]) / 2;
  for (double x : margins) {
    if (x < 0.1 * tolerance) ++m.near_edge;
    if (x < 0) ++m.outside;
  }
  return m;
}

}  // namespace

SuiteMargins MarginsOf(const SuiteValidation& validation, const scoring::Preset& preset) {
  std::vector<double> dx, dy, dz, dyaw, position;
  const double tm = preset.tolerance_m, td = preset.tolerance_deg;
  for (const TaskValidation& task : validation.tasks) {
    for (const v1::Action& e : task.errors) {
      dx.push_back(tm - e.dx());
      dy.push_back(tm - e.dy());
      dz.push_back(tm - e.dz());
      dyaw.push_back(td - e.dyaw());
      position.push_back(tm - std::max({e.dx(), e.dy(), e.dz()}));
    }
  }
  SuiteMargins out;
  out.dx = Summarize(std::move(dx), tm);
  out.dy = Summarize(std::move(dy), tm);
  out.dz = Summarize(std::move(dz), tm);
  out.dyaw = Summarize(std::move(dyaw), td);
  out.position = Summarize(std::move(position), tm);
  return out;
}

}  // namespace uavfarm::skills
