#include "coordinator/episode_plot.h"

#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "scoring/match.h"

namespace uavfarm::coordinator {
namespace {

scoring::NedPoint At(const v1::State& s) { return {s.x(), s.y(), s.z()}; }

std::string ActionText(const v1::Action& a) {
  return absl::StrFormat("[%.1f, %.1f, %.1f, %.0f]", a.dx(), a.dy(), a.dz(), a.dyaw());
}

v1::Action Transition(const v1::State& before, const v1::State& after) {
  v1::Action a;
  a.set_dx(after.x() - before.x());
  a.set_dy(after.y() - before.y());
  a.set_dz(after.z() - before.z());
  a.set_dyaw(scoring::WrapYawDeg(after.yaw() - before.yaw()));
  return a;
}

}  // namespace

absl::StatusOr<scoring::FlightPathPlot> EpisodeFlightPlot(const v1::EpisodeSpec& episode,
                                                          const v1::EpisodeResult& result,
                                                          int iteration) {
  if (result.iterations().empty()) {
    return absl::FailedPreconditionError(absl::StrCat(
        "episode ", result.episode_id(), " recorded no iterations",
        result.failure_reason().empty() ? "" : absl::StrCat(" (", result.failure_reason(), ")")));
  }
  const v1::IterationRecord* rec = nullptr;
  if (iteration < 0) {
    int pick = result.iterations(result.iterations_size() - 1).iteration();
    int best_cap = -1;
    for (const v1::CapResult& c : result.caps()) {
      if (c.cap() > best_cap) best_cap = c.cap(), pick = c.final_iteration();
    }
    iteration = pick;
  }
  for (const v1::IterationRecord& r : result.iterations()) {
    if (r.iteration() == iteration) rec = &r;
  }
  if (rec == nullptr) {
    return absl::NotFoundError(absl::StrCat("episode ", result.episode_id(), " has no iteration ",
                                            iteration, " (it has 0..",
                                            result.iterations_size() - 1, ")"));
  }
  absl::StatusOr<scoring::Preset> preset = scoring::ResolveScoring(episode.scoring());
  if (!preset.ok()) return preset.status();
  absl::StatusOr<scoring::Matcher> matcher = scoring::ParseMatcher(episode.scoring().matcher());
  if (!matcher.ok()) return matcher.status();

  const v1::Trace& trace = rec->trace();
  scoring::FlightPath flown;
  flown.name = absl::StrCat("flown (iteration ", rec->iteration(), ")");
  if (!trace.samples().empty()) {
    for (const v1::TraceSample& s : trace.samples()) flown.points.push_back(At(s.state()));
  } else {
    for (const v1::SkillCall& c : trace.calls()) {
      if (flown.points.empty()) flown.points.push_back(At(c.before()));
      flown.points.push_back(At(c.after()));
    }
  }
  // Detected actions: the scoring flight's, else the trace's calls past the thresholds.
  std::vector<v1::Action> detected;
  std::vector<scoring::NedPoint> detected_at;
  if (!rec->scored_actions().empty()) {
    for (const v1::DetectedAction& a : rec->scored_actions()) {
      detected.push_back(a.transition());
      detected_at.push_back(At(a.after()));
    }
  } else {
    for (const v1::SkillCall& c : trace.calls()) {
      v1::Action t = Transition(c.before(), c.after());
      if (!scoring::IsDetectedAction(t, *preset)) continue;
      detected.push_back(t);
      detected_at.push_back(At(c.after()));
    }
  }
  const auto& gt_field = episode.task().ground_truth();
  const std::vector<v1::Action> gt(gt_field.begin(), gt_field.end());
  const scoring::MatchResult match = scoring::MatchActions(*matcher, detected, gt, *preset);
  std::vector<int> gt_of_detected(detected.size(), -1);
  for (size_t k = 0; k < match.matched_detected_index.size(); ++k) {
    if (match.matched_detected_index[k] >= 0) gt_of_detected[match.matched_detected_index[k]] = k;
  }
  for (size_t j = 0; j < detected.size(); ++j) {
    scoring::ActionMarker m;
    m.number = static_cast<int>(j) + 1;
    m.at = detected_at[j];
    // Past the end of the ground truth the positional rule ignores an action; it is extra,
    // not wrong.
    const bool ignored = *matcher == scoring::Matcher::kPositional && j >= gt.size();
    m.mismatch = gt_of_detected[j] < 0 && !ignored;
    m.tooltip = absl::StrCat("action ", m.number, ": ", ActionText(detected[j]));
    if (gt_of_detected[j] >= 0) {
      absl::StrAppend(&m.tooltip, " matches expected ", gt_of_detected[j] + 1);
    } else if (ignored) {
      absl::StrAppend(&m.tooltip, " (extra, ignored by scoring)");
    } else if (j < gt.size()) {
      absl::StrAppend(&m.tooltip, " MISMATCH, expected ", ActionText(gt[j]));
    } else {
      absl::StrAppend(&m.tooltip, " MISMATCH (matches no expected action)");
    }
    flown.actions.push_back(std::move(m));
  }

  scoring::FlightPath truth;
  truth.name = "ground truth";
  truth.reference = true;
  scoring::NedPoint p;
  if (!flown.points.empty()) {
    p = flown.points.front();
  } else if (episode.task().has_start()) {
    p = At(episode.task().start());
  } else {
    p = {0, 0, -10};  // The published start: hovering 10 m up at the origin.
  }
  truth.points.push_back(p);
  for (size_t k = 0; k < gt.size(); ++k) {
    p.x += gt[k].dx();
    p.y += gt[k].dy();
    p.z += gt[k].dz();
    truth.points.push_back(p);
    scoring::ActionMarker m;
    m.number = static_cast<int>(k) + 1;
    m.at = p;
    m.mismatch = match.matched_detected_index[k] < 0;
    m.tooltip = absl::StrCat("expected ", m.number, ": ", ActionText(gt[k]),
                             m.mismatch ? " (not matched)" : "");
    truth.actions.push_back(std::move(m));
  }

  scoring::FlightPathPlot plot;
  plot.title = absl::StrCat("Episode ", result.episode_id(), " — ", episode.task().id(), ", ",
                            episode.method().name(), ", repetition ", episode.repetition());
  plot.paths = {truth, flown};
  plot.notes.push_back(absl::StrFormat(
      "Iteration %d: %d of %d expected actions matched (completeness %.1f%%), %s matcher, "
      "tolerance %.2g m / %.2g deg (%s).",
      rec->iteration(), match.correct, match.expected, 100 * match.completeness,
      scoring::MatcherName(*matcher), preset->tolerance_m, preset->tolerance_deg, preset->name));
  plot.notes.push_back("NED world frame: North = x, East = y, altitude = -z; metres. Ground "
                       "truth drawn from the flight's start.");
  if (!trace.error().empty()) {
    plot.notes.push_back(absl::StrCat("Runtime error: ", trace.error()));
  }
  if (rec->generator_truncated() || rec->evaluator_truncated()) {
    const char* whose = !rec->evaluator_truncated() ? "generator's reply was"
                        : !rec->generator_truncated() ? "evaluator's reply was"
                                                      : "generator's and evaluator's replies were";
    plot.notes.push_back(absl::StrCat("The ", whose, " cut off at the token limit (finish reason "
                                      "\"length\")."));
  }
  const std::string text = episode.task().text();
  if (!text.empty()) {
    plot.notes.push_back(absl::StrCat("Task: ", text.size() > 150 ? text.substr(0, 147) + "..."
                                                                   : text));
  }
  return plot;
}

}  // namespace uavfarm::coordinator
