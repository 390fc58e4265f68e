#include "llm_gateway/providers/synthetic/flight_plan.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "base/angles.h"

namespace uavfarm::synthetic {
namespace {

constexpr double kEps = 0.05;      // Metres: below this an axis does not move.
constexpr double kYawEps = 0.5;    // Degrees.

struct OperatorInfo {
  ErrorOperator op;
  const char* name;
};

constexpr OperatorInfo kOperators[] = {
    {ErrorOperator::kWrongTurnDirection, "wrong_turn_direction"},
    {ErrorOperator::kMissingTurn, "missing_turn"},
    {ErrorOperator::kExtraTurn, "extra_turn"},
    {ErrorOperator::kWrongDistance, "wrong_distance"},
    {ErrorOperator::kWrongClimb, "wrong_climb"},
    {ErrorOperator::kDirectionSwapped, "direction_swapped"},
    {ErrorOperator::kFrameConfusion, "frame_confusion"},
    {ErrorOperator::kReverseNotMirrored, "reverse_not_mirrored"},
    {ErrorOperator::kTurn45, "turn_45_instead_of_90"},
    {ErrorOperator::kDropAction, "drop_action"},
    {ErrorOperator::kDuplicateAction, "duplicate_action"},
    {ErrorOperator::kSyntaxError, "syntax_error"},
    {ErrorOperator::kUnknownMethod, "unknown_method"},
};

// [0, 360), a heading less than 1e-9 short of 360 read as north (0).
double Wrap360(double deg) {
  const double w = base::WrapDeg360(deg);
  return w >= 360.0 - 1e-9 ? 0 : w;
}

double Clean(double v) {
  const double r = std::round(v * 1e6) / 1e6;
  return r == 0 ? 0.0 : r;  // No "-0" in written code.
}

v1::Action MakeAction(double dx, double dy, double dz, double dyaw) {
  v1::Action a;
  a.set_dx(Clean(dx));
  a.set_dy(Clean(dy));
  a.set_dz(Clean(dz));
  a.set_dyaw(Clean(dyaw));
  return a;
}

bool Horizontal(const v1::Action& a) { return std::abs(a.dx()) > kEps || std::abs(a.dy()) > kEps; }
bool Vertical(const v1::Action& a) { return std::abs(a.dz()) > kEps; }
bool Turning(const v1::Action& a) { return std::abs(a.dyaw()) > kYawEps; }

bool MentionsTakeoff(const v1::Task& task) {
  const std::string text = absl::AsciiStrToLower(task.text());
  return absl::StrContains(text, "take off") || absl::StrContains(text, "takeoff") ||
         absl::StrContains(text, "take-off");
}

// Body-frame [forward, right] of a world displacement at heading `h` degrees, and back.
void WorldToBody(double wx, double wy, double h, double* bx, double* by) {
  const double r = h * M_PI / 180.0;
  *bx = wx * std::cos(r) + wy * std::sin(r);
  *by = -wx * std::sin(r) + wy * std::cos(r);
}
void BodyToWorld(double bx, double by, double h, double* wx, double* wy) {
  const double r = h * M_PI / 180.0;
  *wx = bx * std::cos(r) - by * std::sin(r);
  *wy = bx * std::sin(r) + by * std::cos(r);
}

struct GtStep {
  StepKind kind;
  v1::Action action;
  double heading_before;  // Heading the ground truth has before this action.
};

absl::StatusOr<std::vector<GtStep>> Classify(const v1::Task& task) {
  std::vector<GtStep> out;
  double h = StartHeading(task);
  const bool takeoff_task = MentionsTakeoff(task);
  for (int i = 0; i < task.ground_truth_size(); ++i) {
    const v1::Action& a = task.ground_truth(i);
    if (!std::isfinite(a.dx()) || !std::isfinite(a.dy()) || !std::isfinite(a.dz()) ||
        !std::isfinite(a.dyaw())) {
      return absl::InvalidArgumentError(absl::StrCat("task '", task.id(), "': ground-truth action ",
                                                     i + 1, " is not finite"));
    }
    GtStep s{StepKind::kMove, a, h};
    if (Turning(a)) {
      if (Horizontal(a) || Vertical(a)) {
        return absl::InvalidArgumentError(absl::StrCat(
            "task '", task.id(), "': ground-truth action ", i + 1,
            " moves and turns at once; the synthetic generator writes one skill call per action"));
      }
      s.kind = StepKind::kTurn;
      h = Wrap360(h + a.dyaw());
    } else if (i == 0 && takeoff_task && !Horizontal(a) && a.dz() < -0.5 && a.dz() > -2.6) {
      s.kind = StepKind::kTakeoff;
    }
    out.push_back(s);
  }
  return out;
}

int ReverseStart(const v1::Task& task, const std::vector<GtStep>& gt) {
  if (!absl::StrContains(absl::AsciiStrToLower(task.text()), "revers")) return -1;
  for (size_t i = gt.size() / 2; i < gt.size(); ++i) {
    if (gt[i].kind == StepKind::kTurn) return static_cast<int>(i);
  }
  return -1;
}

bool Applies(ErrorOperator op, const v1::Task& task, const std::vector<GtStep>& gt, int i) {
  if (i < 0 || i >= static_cast<int>(gt.size())) return false;
  const GtStep& s = gt[i];
  const bool turn = s.kind == StepKind::kTurn;
  const bool move = s.kind == StepKind::kMove;
  const bool horizontal = move && Horizontal(s.action);
  switch (op) {
    case ErrorOperator::kWrongTurnDirection:
      return turn && std::abs(s.action.dyaw()) < 179.0;
    case ErrorOperator::kMissingTurn:
      return turn;
    case ErrorOperator::kExtraTurn:
    case ErrorOperator::kWrongDistance:
    case ErrorOperator::kDirectionSwapped:
    case ErrorOperator::kDuplicateAction:
      return horizontal;
    case ErrorOperator::kWrongClimb:
      return move && !Horizontal(s.action) && Vertical(s.action);
    case ErrorOperator::kFrameConfusion:
      return horizontal && std::abs(Wrap360(s.heading_before + 180.0) - 180.0) > 1.0;
    case ErrorOperator::kReverseNotMirrored:
      return i == ReverseStart(task, gt);
    case ErrorOperator::kTurn45:
      return turn && std::abs(std::abs(s.action.dyaw()) - 90.0) < 1.0;
    case ErrorOperator::kDropAction:
    case ErrorOperator::kUnknownMethod:
      return s.kind != StepKind::kTakeoff;
    case ErrorOperator::kSyntaxError:
      return true;
  }
  return false;
}

// One emission pass over the ground truth; `affected[e]` tells whether error e changed anything.
class EmitPass {
 public:
  EmitPass(const v1::Task& task, const std::vector<GtStep>& gt,
           const std::vector<InjectedError>& errors, std::vector<bool>* affected)
      : gt_(gt), errors_(errors), affected_(*affected), h_(StartHeading(task)) {
    plan_.errors = errors;
    plan_.body_frame_task = IsBodyFrameTask(task);
    plan_.start_heading = StartHeading(task);
    plan_.error_positions.assign(errors.size(), -1);
    affected_.assign(errors.size(), false);
  }

  Plan Run() {
    for (int i = 0; i < static_cast<int>(gt_.size()); ++i) EmitGtStep(i);
    if (syntax_error_ >= 0) {
      plan_.failure = ScriptFailure::kSyntaxError;
      // The parser rejects the whole file: nothing runs.
      plan_.executed_steps = 0;
    } else if (plan_.failure == ScriptFailure::kUnknownMethod) {
      plan_.executed_steps = plan_.failing_step;
    } else {
      plan_.executed_steps = static_cast<int>(plan_.steps.size());
    }
    return std::move(plan_);
  }

 private:
  void Mark(int e, int position) {
    affected_[e] = true;
    if (plan_.error_positions[e] < 0) plan_.error_positions[e] = position;
  }

  // The error of `op` aimed at the current ground-truth step, or -1.
  int Find(ErrorOperator op) const {
    for (int e : here_) {
      if (errors_[e].op == op) return e;
    }
    return -1;
  }

  int NextPosition() const { return static_cast<int>(plan_.steps.size()); }

  void EmitGtStep(int i) {
    here_.clear();
    for (size_t e = 0; e < errors_.size(); ++e) {
      if (errors_[e].target == i) here_.push_back(static_cast<int>(e));
    }
    if (int e = Find(ErrorOperator::kFrameConfusion); e >= 0) {
      confusion_error_ = e;
      confusion_left_ = std::max(1, errors_[e].param);
    }
    if (int e = Find(ErrorOperator::kReverseNotMirrored); e >= 0) reverse_error_ = e;
    const GtStep& g = gt_[i];
    const int first_step = NextPosition();

    if (int e = Find(ErrorOperator::kDropAction); e >= 0) {
      Mark(e, first_step);
      if (g.kind == StepKind::kMove && Horizontal(g.action) && confusion_left_ > 0) {
        --confusion_left_;
      }
      return;
    }
    if (int e = Find(ErrorOperator::kExtraTurn); e >= 0) AddExtraTurn(e);

    PlanStep step;
    step.kind = g.kind;
    step.gt_index = i;
    if (g.kind == StepKind::kTakeoff) {
      step.executed = g.action;
      step.described = g.action;
    } else if (g.kind == StepKind::kTurn) {
      if (!EmitTurn(g, first_step, step)) return;
    } else {
      EmitMove(g, first_step, step);
    }
    AddScriptErrors(step);
    plan_.steps.push_back(step);
    if (int e = Find(ErrorOperator::kDuplicateAction); e >= 0) {
      PlanStep copy = step;
      copy.errors = {e};
      Mark(e, NextPosition());
      plan_.steps.push_back(copy);
    }
  }

  void AddExtraTurn(int e) {
    PlanStep t;
    t.kind = StepKind::kTurn;
    const double dyaw = errors_[e].param < 0 ? -90.0 : 90.0;
    t.executed = MakeAction(0, 0, 0, dyaw);
    t.described = t.executed;
    t.errors.push_back(e);
    Mark(e, NextPosition());
    plan_.steps.push_back(t);
    h_ = Wrap360(h_ + dyaw);
  }

  // False when the turn is left out (a missing turn).
  bool EmitTurn(const GtStep& g, int first_step, PlanStep& step) {
    double dyaw = g.action.dyaw();
    if (int e = Find(ErrorOperator::kMissingTurn); e >= 0) {
      Mark(e, first_step);
      return false;
    }
    if (int e = Find(ErrorOperator::kWrongTurnDirection); e >= 0) {
      dyaw = -dyaw;
      step.errors.push_back(e);
      Mark(e, first_step);
    }
    if (int e = Find(ErrorOperator::kTurn45); e >= 0) {
      dyaw = dyaw < 0 ? -45.0 : 45.0;
      step.errors.push_back(e);
      Mark(e, first_step);
    }
    if (reverse_error_ >= 0 && std::abs(dyaw) < 179.0) {
      dyaw = -dyaw;
      step.errors.push_back(reverse_error_);
      Mark(reverse_error_, first_step);
    }
    step.executed = MakeAction(0, 0, 0, dyaw);
    step.described = step.executed;
    h_ = Wrap360(h_ + dyaw);
    return true;
  }

  void EmitMove(const GtStep& g, int first_step, PlanStep& step) {
    double dx = g.action.dx(), dy = g.action.dy(), dz = g.action.dz();
    const bool horizontal = Horizontal(g.action);
    if (int e = Find(ErrorOperator::kWrongDistance); e >= 0) {
      const double length = std::hypot(dx, dy);
      const double wanted = errors_[e].param / 10.0;
      if (length > kEps && wanted > 0 && std::abs(wanted - length) > 0.5) {
        dx *= wanted / length;
        dy *= wanted / length;
        step.errors.push_back(e);
        Mark(e, first_step);
      }
    }
    if (int e = Find(ErrorOperator::kDirectionSwapped); e >= 0) {
      if (std::abs(dx) >= std::abs(dy)) {
        dx = -dx;
      } else {
        dy = -dy;
      }
      step.errors.push_back(e);
      Mark(e, first_step);
    }
    if (int e = Find(ErrorOperator::kWrongClimb); e >= 0) {
      const double wanted = errors_[e].param / 10.0;
      if (wanted > 0 && std::abs(wanted - std::abs(dz)) > 0.5) {
        dz = dz < 0 ? -wanted : wanted;
        step.errors.push_back(e);
        Mark(e, first_step);
      }
    }
    bool confused = horizontal && confusion_left_ > 0;
    if (horizontal && confusion_left_ > 0) --confusion_left_;
    // What a writer who keeps the frames apart would fly, and what a confused one flies.
    PlanStep normal = step;
    PlanStep mixed = step;
    if (plan_.body_frame_task && horizontal) {
      // The task speaks in body terms: the writer believes in `b` and turns it into world
      // coordinates with the heading the drone has when the code runs; confused, it passes
      // `b` to fly_to as if it were a world offset.
      double bx = 0, by = 0;
      WorldToBody(dx, dy, g.heading_before, &bx, &by);
      double wx = 0, wy = 0;
      BodyToWorld(bx, by, h_, &wx, &wy);
      normal.described = MakeAction(bx, by, dz, 0);
      normal.executed = MakeAction(wx, wy, dz, 0);
      normal.body_frame = true;
      normal.body = MakeAction(bx, by, dz, 0);
      mixed.described = normal.described;
      mixed.executed = MakeAction(bx, by, dz, 0);
    } else {
      // A world task: confused, the writer treats "east" as the drone's right.
      double wx = 0, wy = 0;
      BodyToWorld(dx, dy, h_, &wx, &wy);
      normal.described = MakeAction(dx, dy, dz, 0);
      normal.executed = normal.described;
      mixed.described = normal.described;
      mixed.executed = MakeAction(wx, wy, dz, 0);
      mixed.body_frame = true;
      mixed.body = MakeAction(dx, dy, dz, 0);
    }
    if (confused && std::abs(mixed.executed.dx() - normal.executed.dx()) < 0.5 &&
        std::abs(mixed.executed.dy() - normal.executed.dy()) < 0.5) {
      confused = false;  // At this heading the two frames agree.
    }
    step = confused ? mixed : normal;
    if (confused) {
      step.errors.push_back(confusion_error_);
      Mark(confusion_error_, first_step);
    }
  }

  // Syntax errors and unknown methods, which make the script fail rather than fly wrong.
  void AddScriptErrors(PlanStep& step) {
    if (int e = Find(ErrorOperator::kSyntaxError); e >= 0) {
      step.errors.push_back(e);
      Mark(e, 0);
      if (syntax_error_ < 0) {
        syntax_error_ = e;
        plan_.failing_step = NextPosition();
      }
    }
    if (int e = Find(ErrorOperator::kUnknownMethod); e >= 0) {
      step.errors.push_back(e);
      Mark(e, NextPosition());
      if (syntax_error_ < 0 && plan_.failure != ScriptFailure::kUnknownMethod) {
        plan_.failure = ScriptFailure::kUnknownMethod;
        plan_.failing_step = NextPosition();
      }
    }
  }

  const std::vector<GtStep>& gt_;
  const std::vector<InjectedError>& errors_;
  std::vector<bool>& affected_;
  Plan plan_;
  double h_;  // The heading the emitted code has reached.
  std::vector<int> here_;  // The errors aimed at the current ground-truth step.
  int confusion_error_ = -1;
  int confusion_left_ = 0;
  int reverse_error_ = -1;
  int syntax_error_ = -1;
};

Plan Emit(const v1::Task& task, const std::vector<GtStep>& gt,
          const std::vector<InjectedError>& errors, std::vector<bool>* affected) {
  return EmitPass(task, gt, errors, affected).Run();
}

}  // namespace

absl::string_view OperatorName(ErrorOperator op) {
  for (const OperatorInfo& info : kOperators) {
    if (info.op == op) return info.name;
  }
  return "unknown";
}

std::optional<ErrorOperator> OperatorFromName(absl::string_view name) {
  for (const OperatorInfo& info : kOperators) {
    if (name == info.name) return info.op;
  }
  return std::nullopt;
}

std::vector<ErrorOperator> AllOperators() {
  std::vector<ErrorOperator> out;
  for (const OperatorInfo& info : kOperators) out.push_back(info.op);
  return out;
}

bool IsBodyFrameTask(const v1::Task& task) {
  return absl::StrContains(absl::AsciiStrToLower(task.text()), "body frame");
}

double StartHeading(const v1::Task& task) {
  return task.has_start() ? Wrap360(task.start().yaw()) : 0.0;
}

bool OperatorApplies(ErrorOperator op, const v1::Task& task, int index) {
  absl::StatusOr<std::vector<GtStep>> gt = Classify(task);
  return gt.ok() && Applies(op, task, *gt, index);
}

std::vector<v1::Action> Plan::ExecutedTransitions() const {
  std::vector<v1::Action> out;
  for (int i = 0; i < executed_steps && i < static_cast<int>(steps.size()); ++i) {
    out.push_back(steps[i].executed);
  }
  return out;
}

absl::StatusOr<Plan> BuildPlan(const v1::Task& task, const std::vector<InjectedError>& errors) {
  absl::StatusOr<std::vector<GtStep>> gt = Classify(task);
  if (!gt.ok()) return gt.status();
  std::vector<InjectedError> kept;
  for (const InjectedError& e : errors) {
    const bool duplicate = std::find(kept.begin(), kept.end(), e) != kept.end();
    if (!duplicate && Applies(e.op, task, *gt, e.target)) kept.push_back(e);
  }
  // Errors that end up changing nothing (a frame confusion at a heading that makes the two
  // frames agree) are not mistakes; drop them so the plan's error list is what it flies.
  for (int round = 0; round < 4; ++round) {
    std::vector<bool> affected;
    Plan plan = Emit(task, *gt, kept, &affected);
    std::vector<InjectedError> effective;
    for (size_t e = 0; e < kept.size(); ++e) {
      if (affected[e]) effective.push_back(kept[e]);
    }
    if (effective.size() == kept.size()) return plan;
    kept = std::move(effective);
  }
  std::vector<bool> affected;
  return Emit(task, *gt, kept, &affected);
}

std::string EncodeErrors(const std::vector<InjectedError>& errors) {
  if (errors.empty()) return "-";
  std::vector<std::string> parts;
  for (const InjectedError& e : errors) {
    parts.push_back(absl::StrCat(OperatorName(e.op), "@", e.target, ":", e.param));
  }
  return absl::StrJoin(parts, ",");
}

absl::StatusOr<std::vector<InjectedError>> DecodeErrors(absl::string_view text) {
  std::vector<InjectedError> out;
  text = absl::StripAsciiWhitespace(text);
  if (text.empty() || text == "-") return out;
  for (absl::string_view item : absl::StrSplit(text, ',')) {
    std::vector<absl::string_view> a = absl::StrSplit(item, '@');
    std::vector<absl::string_view> b;
    if (a.size() == 2) b = absl::StrSplit(a[1], ':');
    InjectedError e;
    std::optional<ErrorOperator> op = a.size() == 2 ? OperatorFromName(a[0]) : std::nullopt;
    if (!op || b.size() != 2 || !absl::SimpleAtoi(b[0], &e.target) ||
        !absl::SimpleAtoi(b[1], &e.param)) {
      return absl::InvalidArgumentError(
          absl::StrCat("bad error item '", item, "' (want operator@target:param)"));
    }
    e.op = *op;
    out.push_back(e);
  }
  return out;
}

}  // namespace uavfarm::synthetic
