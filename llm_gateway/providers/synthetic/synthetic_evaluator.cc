#include "llm_gateway/providers/synthetic/synthetic_evaluator.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "base/angles.h"
#include "llm_gateway/providers/synthetic/synthetic_config.h"

namespace uavfarm::synthetic {
namespace {

// Through [0, 360) first, as this evaluator always has: a negative angle comes out rounded to
// 360's grid (2^-44), so its judgements stay bit-identical to earlier versions.
double Wrap180(double deg) { return base::WrapDeg180(base::WrapDeg360(deg)); }

std::string Num(double v) {
  const double r = std::round(v);
  if (std::abs(v - r) < 0.05) return absl::StrCat(static_cast<long long>(r));
  return absl::StrFormat("%.1f", v);
}

bool IsTakeoffLike(const v1::Action& a) {
  return std::abs(a.dx()) < 0.5 && std::abs(a.dy()) < 0.5 && a.dz() < -0.5 && a.dz() > -2.6 &&
         std::abs(a.dyaw()) < 1;
}
bool IsTurn(const v1::Action& a) {
  return std::abs(a.dyaw()) > 1 && std::abs(a.dx()) < 0.5 && std::abs(a.dy()) < 0.5 &&
         std::abs(a.dz()) < 0.5;
}

// "5 meters east", "5 meters up", "5 meters north and 5 meters east".
std::string Displacement(const v1::Action& a) {
  std::vector<std::string> parts;
  if (std::abs(a.dx()) >= 0.5) {
    parts.push_back(absl::StrCat(Num(std::abs(a.dx())), " meters ", a.dx() > 0 ? "north" : "south"));
  }
  if (std::abs(a.dy()) >= 0.5) {
    parts.push_back(absl::StrCat(Num(std::abs(a.dy())), " meters ", a.dy() > 0 ? "east" : "west"));
  }
  if (std::abs(a.dz()) >= 0.5) {
    parts.push_back(absl::StrCat(Num(std::abs(a.dz())), " meters ", a.dz() < 0 ? "up" : "down"));
  }
  if (parts.empty()) return "nowhere";
  return absl::StrJoin(parts, " and ");
}

std::string TurnText(double dyaw) {
  if (std::abs(std::abs(dyaw) - 180) < 1) return "180 degrees";
  return absl::StrCat(Num(std::abs(dyaw)), " degrees ", dyaw < 0 ? "counterclockwise" : "clockwise");
}

std::string Vector(const v1::Action& a) {
  return absl::StrCat("[", Num(a.dx()), ", ", Num(a.dy()), ", ", Num(a.dz()), ", ", Num(a.dyaw()),
                      "]");
}

std::string WhatItDoes(const ParsedAction& p) {
  switch (p.kind) {
    case ParsedKind::kTakeoff:
      return "takes off";
    case ParsedKind::kLand:
      return "lands";
    case ParsedKind::kTurn:
      return absl::StrCat("turns ", TurnText(p.transition.dyaw()));
    case ParsedKind::kMove:
      return absl::StrCat("flies ", Displacement(p.transition));
    case ParsedKind::kError:
      return "fails with an error";
    case ParsedKind::kUnreadable:
      break;
  }
  return absl::StrCat("does \"", p.text, "\"");
}

std::string WhatTaskNeeds(const v1::Action& g) {
  if (IsTakeoffLike(g)) return "a take-off";
  if (IsTurn(g)) return absl::StrCat("a turn of ", TurnText(g.dyaw()));
  return absl::StrCat("flying ", Displacement(g));
}

const char* DominantDirection(const v1::Action& a) {
  const double ax = std::abs(a.dx()), ay = std::abs(a.dy()), az = std::abs(a.dz());
  if (ax >= ay && ax >= az) return a.dx() > 0 ? "north" : "south";
  if (ay >= az) return a.dy() > 0 ? "east" : "west";
  return a.dz() < 0 ? "up" : "down";
}

// The feedback sentence for a mismatch of parsed action `p` (number k) with ground truth `g`.
std::string Describe(int k, const ParsedAction& p, const v1::Action& g, bool numerical) {
  if (p.error) return absl::StrCat("Action ", k, " fails with an error: ", p.text, ".");
  if (numerical && (p.kind == ParsedKind::kMove || p.kind == ParsedKind::kTurn)) {
    return absl::StrCat("Action ", k, " is ", Vector(p.transition), " instead of ", Vector(g),
                        ".");
  }
  if (p.kind == ParsedKind::kTurn && IsTurn(g)) {
    const double a = p.transition.dyaw(), b = g.dyaw();
    if ((a < 0) != (b < 0) && std::abs(std::abs(a) - 180) > 1 && std::abs(std::abs(b) - 180) > 1) {
      return absl::StrCat("Action ", k, " turns ", a < 0 ? "counterclockwise" : "clockwise",
                          " instead of ", b < 0 ? "counterclockwise" : "clockwise",
                          ", so the following headings are wrong.");
    }
    return absl::StrCat("Action ", k, " turns ", Num(std::abs(a)), " degrees instead of ",
                        Num(std::abs(b)), " degrees.");
  }
  if (p.kind == ParsedKind::kMove && !IsTurn(g) && !IsTakeoffLike(g)) {
    const std::string got = DominantDirection(p.transition);
    const std::string want = DominantDirection(g);
    const double got_len = std::sqrt(p.transition.dx() * p.transition.dx() +
                                     p.transition.dy() * p.transition.dy() +
                                     p.transition.dz() * p.transition.dz());
    const double want_len = std::sqrt(g.dx() * g.dx() + g.dy() * g.dy() + g.dz() * g.dz());
    if (got != want) {
      return absl::StrCat("Action ", k, " flies ", got, " instead of ", want, ".");
    }
    return absl::StrCat("Action ", k, " flies ", Num(got_len), " meters ", got, " instead of ",
                        Num(want_len), " meters.");
  }
  return absl::StrCat("Action ", k, " ", WhatItDoes(p), ", but the task needs ", WhatTaskNeeds(g),
                      " here.");
}

bool Matches(const ParsedAction& p, const v1::Action& g, const v1::SyntheticEvaluatorParams& params) {
  if (p.error) return false;
  switch (p.kind) {
    case ParsedKind::kTakeoff:
      return IsTakeoffLike(g);
    case ParsedKind::kLand:
      return g.dz() > 0.5 && std::abs(g.dx()) < 0.5 && std::abs(g.dy()) < 0.5 && std::abs(g.dyaw()) < 1;
    case ParsedKind::kMove:
    case ParsedKind::kTurn: {
      const v1::Action& a = p.transition;
      auto close = [&](double x, double y) {
        return std::abs(x - y) <= params.tolerance_m() + params.tolerance_rel() * std::abs(y);
      };
      return close(a.dx(), g.dx()) && close(a.dy(), g.dy()) && close(a.dz(), g.dz()) &&
             std::abs(Wrap180(a.dyaw() - g.dyaw())) <= params.tolerance_deg();
    }
    default:
      return false;
  }
}

// Complaints a confused evaluator makes about a correct action.
constexpr const char* kFalseComplaints[] = {
    " does not keep the heading the task asks for while flying.",
    " leaves the square pattern the task describes.",
    " is in the wrong place of the sequence; the pattern should start differently.",
    " does not face the interior of the square as the task requires.",
};
constexpr const char* kVague[] = {
    "The flight path does not match the pattern in the task description.",
    "The orientation of the drone does not follow the task on every side.",
    "The actions do not form the required square pattern.",
};

}  // namespace

std::string ConfigFromParts(const std::vector<std::string>& parts) {
  bool rules = false, references = false;
  for (const std::string& p : parts) {
    rules |= p == "rules";
    references |= p == "references";
  }
  if (rules && references) return "all";
  if (rules) return "roles+rules";
  if (references) return "roles+references";
  return "roles";
}

std::string ConfigFromPrompt(absl::string_view prompt) {
  const std::string lower = absl::AsciiStrToLower(prompt);
  std::vector<std::string> parts = {"roles"};
  if (absl::StrContains(lower, "rules") || absl::StrContains(lower, "must pay attention")) {
    parts.push_back("rules");
  }
  if (absl::StrContains(lower, "for reference")) parts.push_back("references");
  return ConfigFromParts(parts);
}

absl::string_view ObservationPart(absl::string_view message) {
  const std::string lower = absl::AsciiStrToLower(message);
  for (absl::string_view marker : {"action steps:", "state changes:"}) {
    const size_t at = lower.find(std::string(marker));
    if (at != std::string::npos) return message.substr(at + marker.size());
  }
  return message;
}

Comparison CompareWithTask(const ParsedObservation& obs, const v1::Task& task,
                           const v1::SyntheticEvaluatorParams& params) {
  Comparison c;
  const bool numerical = obs.format == ObservationFormat::kNumerical;
  const int n = static_cast<int>(obs.actions.size());
  const int m = task.ground_truth_size();
  if (n == 0 && obs.has_error) {
    c.description = absl::StrCat("The code stops with an error before any action: ",
                                 obs.error_text, ".");
    return c;
  }
  for (int k = 0; k < std::min(n, m); ++k) {
    if (!Matches(obs.actions[k], task.ground_truth(k), params)) {
      c.first_mismatch = k;
      c.description = Describe(obs.actions[k].number > 0 ? obs.actions[k].number : k + 1,
                               obs.actions[k], task.ground_truth(k), numerical);
      return c;
    }
  }
  if (n < m) {
    c.first_mismatch = n;
    c.description = absl::StrCat("Action ", n + 1, " is missing: the task still needs ",
                                 WhatTaskNeeds(task.ground_truth(n)),
                                 n > 0 ? absl::StrCat(" after Action ", n) : std::string(), ".");
    return c;
  }
  if (n > m) {
    c.first_mismatch = m;
    c.description = absl::StrCat("Action ", m + 1, " ", WhatItDoes(obs.actions[m]),
                                 ", which the task does not ask for.");
    return c;
  }
  c.matches = true;
  return c;
}

Verdict Evaluate(const v1::SyntheticEvaluatorParams& params, const EvaluatorCase& ec,
                 SeededRandom& random) {
  Verdict v;
  const ParsedObservation obs = ParseObservation(ec.observation, ec.format,
                                                 ec.task->has_start() ? ec.task->start().yaw() : 0);
  v.readable = obs.readable;
  const std::string format(FormatName(obs.format));
  const v1::EvaluatorCell* cell = FindCell(params, format, ec.config);
  v1::EvaluatorCell fallback;  // No cell: a coin-flipping evaluator, which the docs warn about.
  fallback.set_sensitivity(0.5);
  fallback.set_specificity(0.5);
  fallback.set_p_localize(0.5);
  if (cell == nullptr) cell = &fallback;
  const double bias = ec.self ? params.self_yes_bias() : 0.0;
  const double p_localize = ec.self ? params.self_p_localize() : cell->p_localize();
  const char* no_word = random.Bernoulli(0.5) ? "NO." : "NO";

  if (!obs.readable) {
    v.truth_matches = false;
    double p_no = params.p_no_unparseable() * (1 - bias);
    v.yes = !random.Bernoulli(p_no);
    v.text = v.yes ? "YES"
                   : absl::StrCat(no_word, " The action steps cannot be matched to the task; the "
                                           "observation does not show the required actions.");
    return v;
  }
  const Comparison cmp = CompareWithTask(obs, *ec.task, params);
  v.truth_matches = cmp.matches;
  if (cmp.matches) {
    const double p_yes = cell->specificity() + (1 - cell->specificity()) * bias;
    v.yes = random.Bernoulli(p_yes);
    if (v.yes) {
      v.text = "YES";
      return v;
    }
    // A false alarm: usually pointing at some action, sometimes vague.
    if (obs.actions.empty() || random.Bernoulli(params.p_vague_unlocalized())) {
      v.text = absl::StrCat(no_word, " ", kVague[random.UniformInt(3)]);
    } else {
      const int k = random.UniformInt(static_cast<int>(obs.actions.size()));
      v.named_action = k + 1;
      v.text = absl::StrCat(no_word, " Action ", k + 1, kFalseComplaints[random.UniformInt(4)]);
    }
    return v;
  }
  const double p_no = cell->sensitivity() * (1 - bias);
  v.yes = !random.Bernoulli(p_no);
  if (v.yes) {
    v.text = "YES";
    return v;
  }
  if (random.Bernoulli(p_localize)) {
    v.localized = true;
    v.named_action = cmp.first_mismatch >= 0 ? cmp.first_mismatch + 1 : 0;
    v.text = absl::StrCat(no_word, " ", cmp.description);
    return v;
  }
  const int n = static_cast<int>(obs.actions.size());
  if (n <= 1 || random.Bernoulli(params.p_vague_unlocalized())) {
    v.text = absl::StrCat(no_word, " ", kVague[random.UniformInt(3)]);
    return v;
  }
  int k = random.UniformInt(n - 1);
  if (k >= cmp.first_mismatch && cmp.first_mismatch >= 0) ++k;  // Any action but the true one.
  if (k >= n) k = n - 1;
  v.named_action = k + 1;
  v.text = absl::StrCat(no_word, " Action ", k + 1, kFalseComplaints[random.UniformInt(4)]);
  return v;
}

}  // namespace uavfarm::synthetic
