#include "sim_worker/episode/flight.h"

#include <memory>
#include <utility>

#include "absl/strings/str_cat.h"
#include "base/random.h"
#include "base/utf8.h"
#include "sim_worker/observe/segmentation.h"
#include "sim_worker/oracle/oracle.h"
#include "sim_worker/script/aw_binding.h"
#include "sim_worker/script/interpreter.h"
#include "sim_worker/script/limits_proto.h"
#include "sim_worker/skills/skills.h"

namespace uavfarm::episode {

uint64_t DeriveSeed(uint64_t seed, absl::string_view label, int64_t index) {
  return base::SplitMix64(base::DeriveSeed(seed, label) ^ static_cast<uint64_t>(index));
}

bool NoiseFree(const v1::SimSettings& settings) {
  return settings.noise_profile().empty() || settings.noise_profile() == "off";
}

absl::StatusOr<v1::Trace> FlyScript(absl::string_view code, const v1::Task& task,
                                    const v1::SimSettings& settings,
                                    const v1::ScriptLimits& limits) {
  std::vector<v1::SceneObject> scene(task.scene().begin(), task.scene().end());
  absl::StatusOr<std::unique_ptr<skills::Drone>> drone = skills::Drone::Create(
      settings, skills::TaskStart(task), task.start_airborne(), std::move(scene));
  if (!drone.ok()) return drone.status();
  script::DroneSkillHost host(drone->get());
  const script::Interpreter interpreter(script::LimitsFromProto(limits));
  const script::RunResult run = interpreter.Run(code, &host);
  v1::Trace trace = (*drone)->Trace();
  // The interpreter's strings are UTF-8; the check keeps a result readable if one ever is not.
  trace.set_log(base::ToValidUtf8(run.log));
  if (!run.ok) {
    trace.set_error(base::ToValidUtf8(
        absl::StrCat(run.error.TypeName(), ": ", run.error.message)));
    trace.set_error_line(run.error.line);
  }
  return trace;
}

FlightScore ScoreTrace(const v1::Trace& trace, const v1::Task& task,
                       const scoring::Preset& preset, scoring::Matcher matcher) {
  FlightScore score;
  score.actions = observe::DetectActions(trace, preset);
  const std::vector<v1::Action> truth(task.ground_truth().begin(), task.ground_truth().end());
  score.match = scoring::MatchActions(matcher, observe::Transitions(score.actions), truth, preset);
  return score;
}

}  // namespace uavfarm::episode
