#include "coordinator/episode_plot.h"

#include <cmath>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/match.h"
#include "absl/strings/str_format.h"
#include "base/angles.h"
#include "coordinator/episode_actions.h"
#include "coordinator/report.h"
#include "scoring/match.h"

namespace uavfarm::coordinator {
namespace {

scoring::NedPoint At(const v1::State& s) { return {s.x(), s.y(), s.z(), s.yaw()}; }

}  // namespace

absl::StatusOr<scoring::FlightPathPlot> EpisodeFlightPlot(const v1::EpisodeSpec& episode,
                                                          const v1::EpisodeResult& result,
                                                          int iteration) {
  absl::StatusOr<const v1::IterationRecord*> picked = PickIteration(result, iteration);
  if (!picked.ok()) return picked.status();
  const v1::IterationRecord* rec = *picked;
  absl::StatusOr<IterationMatch> scored = MatchIteration(episode, *rec);
  if (!scored.ok()) return scored.status();
  const scoring::MatchResult& match = scored->match;
  const std::vector<v1::Action>& gt = scored->expected;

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
  // A heading arrow where each skill call ended; without calls, where each action ended.
  for (const v1::SkillCall& c : trace.calls()) flown.headings.push_back(At(c.after()));
  if (trace.calls().empty()) {
    for (const DetectedAction& d : scored->detected) flown.headings.push_back(At(d.after));
  }
  for (size_t j = 0; j < scored->detected.size(); ++j) {
    const DetectedAction& d = scored->detected[j];
    scoring::ActionMarker m;
    m.number = static_cast<int>(j) + 1;
    m.at = At(d.after);
    m.mismatch = d.expected < 0 && !d.extra;
    m.tooltip = absl::StrCat("action ", m.number, ": ", ActionText(d.transition), ", heading ",
                             absl::StrFormat("%.0f", base::WrapDeg360(d.after.yaw())));
    if (d.expected >= 0) {
      absl::StrAppend(&m.tooltip, " matches expected ", d.expected + 1);
    } else if (d.extra) {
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
    p = {0, 0, -10, 0};  // The published start: hovering 10 m up at the origin, facing north.
  }
  if (std::isnan(p.yaw)) p.yaw = 0;
  truth.points.push_back(p);
  for (size_t k = 0; k < gt.size(); ++k) {
    p.x += gt[k].dx();
    p.y += gt[k].dy();
    p.z += gt[k].dz();
    p.yaw = base::WrapDeg360(p.yaw + gt[k].dyaw());  // The expected heading: start yaw + turns so far.
    truth.points.push_back(p);
    truth.headings.push_back(p);
    scoring::ActionMarker m;
    m.number = static_cast<int>(k) + 1;
    m.at = p;
    m.mismatch = match.matched_detected_index[k] < 0;
    m.tooltip = absl::StrCat("expected ", m.number, ": ", ActionText(gt[k]), ", heading ",
                             absl::StrFormat("%.0f", p.yaw), m.mismatch ? " (not matched)" : "");
    truth.actions.push_back(std::move(m));
  }

  scoring::FlightPathPlot plot;
  plot.title = absl::StrCat("Episode ", result.episode_id(), " — ", episode.task().id(), ", ",
                            episode.method().name(), ", repetition ", episode.repetition());
  plot.paths = {truth, flown};
  // The synthetic provider's model names all start so (llm_gateway SyntheticModelName).
  if (absl::StartsWith(rec->generator_model(), "synthetic") ||
      absl::StartsWith(rec->evaluator_model(), "synthetic")) {
    plot.banner = kSyntheticFigureBanner;
  }
  plot.notes.push_back(absl::StrFormat(
      "Iteration %d: %d of %d expected actions matched (completeness %.1f%%), %s matcher, "
      "tolerance %.2g m / %.2g deg (%s).",
      rec->iteration(), match.correct, match.expected, 100 * match.completeness,
      scoring::MatcherName(scored->matcher), scored->preset.tolerance_m, scored->preset.tolerance_deg,
      scored->preset.name));
  plot.notes.push_back("NED world frame: North = x, East = y, altitude = -z; metres. Ground "
                       "truth drawn from the flight's start position and heading.");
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
  std::string text = episode.task().text();
  if (text.size() > 600) {  // Notes wrap; only a very long task is shortened, at a character.
    size_t cut = 597;
    while (cut > 0 && (static_cast<unsigned char>(text[cut]) & 0xC0) == 0x80) --cut;
    text = text.substr(0, cut) + "...";
  }
  if (!text.empty()) plot.notes.push_back(absl::StrCat("Task: ", text));
  return plot;
}

}  // namespace uavfarm::coordinator
