#include "scoring/match.h"

#include <cmath>
#include <cstdlib>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "base/angles.h"

namespace uavfarm {
namespace scoring {
namespace {

// The published code's detection thresholds; the paper gives none of its own.
constexpr double kDetectXyM = 2.0;
constexpr double kDetectZM = 1.0;
constexpr double kDetectYawDeg = 30.0;

std::vector<Preset> KnownPresets() {
  return {
      Preset{"paper", 1.0, 4.0, kDetectXyM, kDetectZM, kDetectYawDeg},
      Preset{"published-code", 1.5, 6.0, kDetectXyM, kDetectZM, kDetectYawDeg},
      // Same values; the name also turns on every published-code behaviour (published_run.h).
      Preset{"published-exact", 1.5, 6.0, kDetectXyM, kDetectZM, kDetectYawDeg},
  };
}

absl::Status ApplyOverride(const char* field, bool has, double value, double* out) {
  if (!has) return absl::OkStatus();
  if (!std::isfinite(value) || value < 0) {
    return absl::InvalidArgumentError(absl::StrCat(
        "scoring.", field, " must be a finite value >= 0, got ", value));
  }
  *out = value;
  return absl::OkStatus();
}

MatchResult Finish(MatchResult result) {
  result.expected = static_cast<int>(result.matched_detected_index.size());
  result.correct = 0;
  for (int index : result.matched_detected_index) {
    if (index >= 0) ++result.correct;
  }
  result.success = result.correct == result.expected;
  result.completeness =
      result.expected == 0 ? 1.0 : static_cast<double>(result.correct) / result.expected;
  return result;
}

MatchResult MatchPositional(const std::vector<v1::Action>& detected,
                            const std::vector<v1::Action>& ground_truth, const Preset& preset) {
  MatchResult result;
  result.matched_detected_index.assign(ground_truth.size(), -1);
  const size_t paired = std::min(detected.size(), ground_truth.size());
  for (size_t k = 0; k < paired; ++k) {
    if (ActionMatches(detected[k], ground_truth[k], preset)) {
      result.matched_detected_index[k] = static_cast<int>(k);
    }
  }
  return Finish(std::move(result));
}

// Longest common subsequence under ActionMatches. suffix[i][j] is the most matches possible
// between ground_truth[i..] and detected[j..]; the walk from the front then recovers one
// maximal alignment, pairing as early as an optimal alignment allows.
MatchResult MatchAligned(const std::vector<v1::Action>& detected,
                         const std::vector<v1::Action>& ground_truth, const Preset& preset) {
  const size_t n = ground_truth.size();
  const size_t m = detected.size();
  std::vector<std::vector<char>> matches(n, std::vector<char>(m, 0));
  for (size_t i = 0; i < n; ++i) {
    for (size_t j = 0; j < m; ++j) {
      matches[i][j] = ActionMatches(detected[j], ground_truth[i], preset) ? 1 : 0;
    }
  }
  std::vector<std::vector<int>> suffix(n + 1, std::vector<int>(m + 1, 0));
  for (size_t i = n; i-- > 0;) {
    for (size_t j = m; j-- > 0;) {
      int best = std::max(suffix[i + 1][j], suffix[i][j + 1]);
      if (matches[i][j]) best = std::max(best, suffix[i + 1][j + 1] + 1);
      suffix[i][j] = best;
    }
  }
  MatchResult result;
  result.matched_detected_index.assign(n, -1);
  size_t i = 0;
  size_t j = 0;
  while (i < n && j < m) {
    if (matches[i][j] && suffix[i][j] == suffix[i + 1][j + 1] + 1) {
      result.matched_detected_index[i] = static_cast<int>(j);
      ++i;
      ++j;
    } else if (suffix[i][j] == suffix[i][j + 1]) {
      ++j;  // Detected action j is an insertion; ground truth i may still pair later.
    } else {
      ++i;  // Ground-truth transition i was not performed.
    }
  }
  return Finish(std::move(result));
}

}  // namespace

absl::StatusOr<Preset> FindPreset(absl::string_view name) {
  for (const Preset& preset : KnownPresets()) {
    if (preset.name == name) return preset;
  }
  return absl::InvalidArgumentError(absl::StrCat("unknown scoring preset \"", name,
                                                 "\"; known presets: ",
                                                 absl::StrJoin(PresetNames(), ", ")));
}

std::vector<std::string> PresetNames() {
  std::vector<std::string> names;
  for (const Preset& preset : KnownPresets()) names.push_back(preset.name);
  return names;
}

absl::StatusOr<Preset> ResolveScoring(const v1::ScoringSpec& spec) {
  absl::StatusOr<Preset> preset = FindPreset(spec.preset().empty() ? "paper" : spec.preset());
  if (!preset.ok()) return preset.status();
  absl::StatusOr<Matcher> matcher = ParseMatcher(spec.matcher());
  if (!matcher.ok()) return matcher.status();
  if (const std::string& r = spec.published().revision();
      !r.empty() && r != "head" && r != "d45e625" && r != "38e3735") {
    return absl::InvalidArgumentError(absl::StrCat(
        "scoring.published.revision must be \"head\" (d45e625, 3-D positions) or \"38e3735\" "
        "(2-D positions), got \"", r, "\""));
  }
  absl::Status status = ApplyOverride("tolerance_m", spec.has_tolerance_m(), spec.tolerance_m(),
                                      &preset->tolerance_m);
  if (status.ok()) {
    status = ApplyOverride("tolerance_deg", spec.has_tolerance_deg(), spec.tolerance_deg(),
                           &preset->tolerance_deg);
  }
  if (status.ok()) {
    status = ApplyOverride("detect_xy_m", spec.has_detect_xy_m(), spec.detect_xy_m(),
                           &preset->detect_xy_m);
  }
  if (status.ok()) {
    status = ApplyOverride("detect_z_m", spec.has_detect_z_m(), spec.detect_z_m(),
                           &preset->detect_z_m);
  }
  if (status.ok()) {
    status = ApplyOverride("detect_yaw_deg", spec.has_detect_yaw_deg(), spec.detect_yaw_deg(),
                           &preset->detect_yaw_deg);
  }
  if (!status.ok()) return status;
  return preset;
}

double WrapYawDeg(double deg) {
  if (!std::isfinite(deg)) return deg;  // Unchanged, as match.h says (base would give NaN).
  return base::WrapDeg180(deg);
}

bool IsDetectedAction(const v1::Action& transition, const Preset& preset) {
  return std::fabs(transition.dx()) > preset.detect_xy_m ||
         std::fabs(transition.dy()) > preset.detect_xy_m ||
         std::fabs(transition.dz()) > preset.detect_z_m ||
         std::fabs(WrapYawDeg(transition.dyaw())) > preset.detect_yaw_deg;
}

std::vector<v1::Action> FilterDetectedActions(const std::vector<v1::Action>& transitions,
                                              const Preset& preset) {
  std::vector<v1::Action> detected;
  for (const v1::Action& transition : transitions) {
    if (IsDetectedAction(transition, preset)) detected.push_back(transition);
  }
  return detected;
}

bool ActionMatches(const v1::Action& detected, const v1::Action& expected, const Preset& preset) {
  // Written as "<=" so NaN (a broken trace) compares false and never matches.
  return std::fabs(detected.dx() - expected.dx()) <= preset.tolerance_m &&
         std::fabs(detected.dy() - expected.dy()) <= preset.tolerance_m &&
         std::fabs(detected.dz() - expected.dz()) <= preset.tolerance_m &&
         std::fabs(WrapYawDeg(detected.dyaw() - expected.dyaw())) <= preset.tolerance_deg;
}

absl::StatusOr<Matcher> ParseMatcher(absl::string_view name) {
  if (name.empty() || name == "positional") return Matcher::kPositional;
  if (name == "aligned") return Matcher::kAligned;
  return absl::InvalidArgumentError(absl::StrCat(
      "unknown scoring matcher \"", name, "\"; known matchers: positional, aligned"));
}

absl::string_view MatcherName(Matcher matcher) {
  switch (matcher) {
    case Matcher::kPositional:
      return "positional";
    case Matcher::kAligned:
      return "aligned";
  }
  return "unknown";
}

MatchResult MatchActions(Matcher matcher, const std::vector<v1::Action>& detected,
                         const std::vector<v1::Action>& ground_truth, const Preset& preset) {
  switch (matcher) {
    case Matcher::kAligned:
      return MatchAligned(detected, ground_truth, preset);
    case Matcher::kPositional:
      break;
  }
  return MatchPositional(detected, ground_truth, preset);
}

}  // namespace scoring
}  // namespace uavfarm
