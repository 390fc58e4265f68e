#include "llm_gateway/providers/synthetic/code_writer.h"

#include <cmath>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "base/angles.h"

namespace uavfarm::synthetic {
namespace {

std::string Num(double v) {
  const double r = std::round(v);
  if (std::abs(v - r) < 1e-6) return absl::StrCat(static_cast<long long>(r));
  std::string s = absl::StrFormat("%.2f", v);
  while (!s.empty() && s.back() == '0') s.pop_back();
  if (!s.empty() && s.back() == '.') s.pop_back();
  return s;
}

// "base + 5", "base - 5" or "base" for 0.
std::string Offset(const std::string& base, double v) {
  if (std::abs(v) < 1e-9) return base;
  return absl::StrCat(base, v < 0 ? " - " : " + ", Num(std::abs(v)));
}

const char* Compass(double heading) {
  static const char* kNames[] = {"north", "east", "south", "west"};
  const double q = base::WrapDeg360(heading) / 90.0;
  const double r = std::round(q);
  if (std::abs(q - r) > 1e-3) return nullptr;
  return kNames[static_cast<int>(r) % 4];
}

std::string DescribeTurn(double dyaw, double heading_after) {
  std::string s;
  if (std::abs(std::abs(dyaw) - 180) < 1e-6) {
    s = "turn 180 degrees";
  } else {
    s = absl::StrCat("turn ", Num(std::abs(dyaw)), " degrees ",
                     dyaw < 0 ? "counterclockwise" : "clockwise");
  }
  if (const char* c = Compass(heading_after)) absl::StrAppend(&s, " to face ", c);
  return s;
}

std::string DescribeMove(const PlanStep& step, bool body_task) {
  const v1::Action& d = step.described;
  std::vector<std::string> parts;
  if (body_task) {
    if (std::abs(d.dx()) > 1e-6) {
      parts.push_back(absl::StrCat(Num(std::abs(d.dx())), " meters ",
                                   d.dx() > 0 ? "forward" : "backward"));
    }
    if (std::abs(d.dy()) > 1e-6) {
      parts.push_back(
          absl::StrCat(Num(std::abs(d.dy())), " meters ", d.dy() > 0 ? "right" : "left"));
    }
  } else {
    if (std::abs(d.dx()) > 1e-6) {
      parts.push_back(
          absl::StrCat(Num(std::abs(d.dx())), " meters ", d.dx() > 0 ? "north" : "south"));
    }
    if (std::abs(d.dy()) > 1e-6) {
      parts.push_back(
          absl::StrCat(Num(std::abs(d.dy())), " meters ", d.dy() > 0 ? "east" : "west"));
    }
  }
  if (std::abs(d.dz()) > 1e-6) {
    parts.push_back(absl::StrCat(d.dz() < 0 ? "up " : "down ", Num(std::abs(d.dz())), " meters"));
  }
  std::string s = absl::StrCat("fly ", absl::StrJoin(parts, " and "));
  if (body_task && (std::abs(d.dx()) > 1e-6 || std::abs(d.dy()) > 1e-6)) {
    absl::StrAppend(&s, " in the drone's body frame");
  }
  return s;
}

class Writer {
 public:
  Writer(const Plan& plan, const ScriptStyle& style) : plan_(plan), style_(style) {}

  std::string Script(const std::string& state_line) {
    Line(absl::StrCat("# ", state_line));
    Line("import math");
    if (style_.position == PositionStyle::kHelper) Helpers();
    double heading = plan_.start_heading;
    for (size_t i = 0; i < plan_.steps.size(); ++i) {
      const PlanStep& step = plan_.steps[i];
      const bool defect_unknown = plan_.failure == ScriptFailure::kUnknownMethod &&
                                  static_cast<int>(i) == plan_.failing_step;
      const bool defect_syntax = SyntaxStep(static_cast<int>(i));
      Blank();
      if (step.kind == StepKind::kTurn) heading += step.executed.dyaw();
      Line(absl::StrCat("## Action ", i + 1, ": ", Describe(step, heading), "."));
      const size_t first_line = lines_.size();
      if (defect_unknown) {
        UnknownCall(step, UnknownVariant());
      } else if (step.kind == StepKind::kTakeoff) {
        Line("aw.takeoff()  # take off from the current position");
      } else if (step.kind == StepKind::kTurn) {
        Turn(step.executed.dyaw());
      } else {
        Move(step);
      }
      if (defect_syntax) BreakSyntax(first_line, SyntaxVariant());
    }
    return absl::StrJoin(lines_, "\n");
  }

 private:
  void Line(std::string s) { lines_.push_back(std::move(s)); }
  void Blank() { lines_.emplace_back(); }

  bool SyntaxStep(int i) const {
    return plan_.failure == ScriptFailure::kSyntaxError && i == plan_.failing_step;
  }
  int Param(ErrorOperator op) const {
    for (const InjectedError& e : plan_.errors) {
      if (e.op == op) return e.param;
    }
    return 0;
  }
  int SyntaxVariant() const { return Param(ErrorOperator::kSyntaxError); }
  int UnknownVariant() const { return Param(ErrorOperator::kUnknownMethod); }

  std::string Describe(const PlanStep& step, double heading_after) const {
    switch (step.kind) {
      case StepKind::kTakeoff:
        return "take off";
      case StepKind::kTurn:
        return DescribeTurn(step.executed.dyaw(), heading_after);
      case StepKind::kMove:
        return DescribeMove(step, plan_.body_frame_task);
    }
    return "";
  }

  // Named distances: the leg length and the climb most used by the plan.
  void Helpers() {
    for (const PlanStep& s : plan_.steps) {
      if (s.kind != StepKind::kMove) continue;
      const double h = std::hypot(s.described.dx(), s.described.dy());
      const double straight = std::max(std::abs(s.described.dx()), std::abs(s.described.dy()));
      if (side_ == 0 && h > 0 && std::abs(h - straight) < 1e-6) side_ = straight;
      if (climb_ == 0 && h == 0 && s.described.dz() < 0) climb_ = -s.described.dz();
    }
    if (side_ > 0) Line(absl::StrCat("side_length = ", Num(side_), "  # meters per side"));
    if (climb_ > 0) Line(absl::StrCat("climb_height = ", Num(climb_), "  # meters to climb"));
  }

  std::string Amount(double v) const {
    const double a = std::abs(v);
    if (style_.position == PositionStyle::kHelper) {
      if (side_ > 0 && std::abs(a - side_) < 1e-6) return "side_length";
      if (climb_ > 0 && std::abs(a - climb_) < 1e-6) return "climb_height";
    }
    return Num(a);
  }
  std::string Off(const std::string& base, double v) const {
    if (std::abs(v) < 1e-9) return base;
    return absl::StrCat(base, v < 0 ? " - " : " + ", Amount(v));
  }

  void EnsureWaypoint() {
    if (waypoint_ready_) return;
    Line("start_position = aw.get_drone_position()  # remember where the pattern starts");
    Line("x = start_position[0]");
    Line("y = start_position[1]");
    Line("z = start_position[2]");
    waypoint_ready_ = true;
  }

  void Turn(double dyaw) {
    if (style_.absolute_yaw) {
      if (!heading_ready_) {
        Line("heading = aw.get_yaw()  # track the heading we command");
        heading_ready_ = true;
      }
      Line(absl::StrCat("heading = ", Offset("heading", dyaw)));
      Line("aw.set_yaw(heading)");
    } else {
      Line("current_yaw = aw.get_yaw()  # get the current yaw of the drone");
      Line(absl::StrCat("aw.set_yaw(", Offset("current_yaw", dyaw), ")"));
    }
  }

  void BodyTrig(const v1::Action& body) {
    Line("current_yaw = aw.get_yaw()");
    Line("radian_yaw = math.radians(-current_yaw)");
    Line(absl::StrCat("body_x = ", Num(body.dx()), "  # forward is positive"));
    Line(absl::StrCat("body_y = ", Num(body.dy()), "  # right is positive"));
  }

  void Move(const PlanStep& step) {
    const v1::Action& e = step.executed;
    if (style_.position == PositionStyle::kWaypoint) {
      EnsureWaypoint();
      if (step.body_frame) {
        BodyTrig(step.body);
        Line("x = x + body_x * math.cos(radian_yaw) + body_y * math.sin(radian_yaw)");
        Line("y = y - body_x * math.sin(radian_yaw) + body_y * math.cos(radian_yaw)");
      } else {
        if (std::abs(e.dx()) > 1e-9) Line(absl::StrCat("x = ", Off("x", e.dx())));
        if (std::abs(e.dy()) > 1e-9) Line(absl::StrCat("y = ", Off("y", e.dy())));
      }
      if (std::abs(e.dz()) > 1e-9) Line(absl::StrCat("z = ", Off("z", e.dz())));
      Line("aw.fly_to([x, y, z])");
      return;
    }
    Line("current_position = aw.get_drone_position()  # get the current position");
    if (step.body_frame) {
      BodyTrig(step.body);
      Line("world_x = current_position[0] + body_x * math.cos(radian_yaw) + body_y * "
           "math.sin(radian_yaw)");
      Line("world_y = current_position[1] - body_x * math.sin(radian_yaw) + body_y * "
           "math.cos(radian_yaw)");
      Line(absl::StrCat("world_z = ", Off("current_position[2]", e.dz())));
      Line("aw.fly_to([world_x, world_y, world_z])");
      return;
    }
    if (std::abs(e.dz()) > 1e-9 && std::abs(e.dx()) < 1e-9 && std::abs(e.dy()) < 1e-9) {
      Line(absl::StrCat("# flying ", e.dz() < 0 ? "up" : "down", " means ",
                        e.dz() < 0 ? "decreasing" : "increasing", " z in NED"));
    }
    Line(absl::StrCat("aw.fly_to([", Off("current_position[0]", e.dx()), ", ",
                      Off("current_position[1]", e.dy()), ", ",
                      Off("current_position[2]", e.dz()), "])"));
  }

  void UnknownCall(const PlanStep& step, int variant) {
    const v1::Action& e = step.executed;
    const std::vector<std::string>& names = UnknownMethodNames();
    if (step.kind == StepKind::kTurn) {
      switch (variant % 3) {
        case 0:
          Line(absl::StrCat("aw.", e.dyaw() < 0 ? names[1] : names[0], "(",
                            Num(std::abs(e.dyaw())), ")"));
          return;
        case 1:
          Line(absl::StrCat("aw.", names[2], "(", Num(e.dyaw()), ")"));
          return;
        default:
          Line("current_yaw = aw.get_yaw()");
          Line(absl::StrCat("aw.", names[3], "(", Offset("current_yaw", e.dyaw()), ")"));
          return;
      }
    }
    switch (variant % 3) {
      case 0:
        Line(absl::StrCat("aw.", names[4], "([", Num(e.dx()), ", ", Num(e.dy()), ", ",
                          Num(e.dz()), "])"));
        return;
      case 1:
        Line(absl::StrCat("aw.", names[5], "(", Num(e.dx()), ", ", Num(e.dy()), ", ",
                          Num(e.dz()), ")"));
        return;
      default:
        Line("current_position = aw.get_drone_position()");
        Line(absl::StrCat("aw.", names[6], "([", Off("current_position[0]", e.dx()), ", ",
                          Off("current_position[1]", e.dy()), ", ",
                          Off("current_position[2]", e.dz()), "])"));
        return;
    }
  }

  // Breaks the last call line of the step just written.
  void BreakSyntax(size_t first_line, int variant) {
    size_t target = lines_.size() - 1;
    for (size_t i = lines_.size(); i-- > first_line;) {
      if (lines_[i].rfind("aw.", 0) == 0) {
        target = i;
        break;
      }
    }
    std::string& line = lines_[target];
    // Strip a trailing comment so the edit lands on code.
    const size_t hash = line.find("  #");
    if (hash != std::string::npos) line.resize(hash);
    switch (variant % 4) {
      case 0:
        if (!line.empty() && line.back() == ')') line.pop_back();  // "(" never closed.
        break;
      case 1:
        line += ")";
        break;
      case 2:
        line = "    " + line;  // Unexpected indent.
        break;
      default: {
        const size_t comma = line.find(", ");
        if (comma != std::string::npos) {
          line.replace(comma, 2, " ");
        } else if (!line.empty() && line.back() == ')') {
          line.pop_back();
        }
        break;
      }
    }
  }

  const Plan& plan_;
  const ScriptStyle& style_;
  std::vector<std::string> lines_;
  double side_ = 0;
  double climb_ = 0;
  bool waypoint_ready_ = false;
  bool heading_ready_ = false;
};

}  // namespace

const std::vector<std::string>& UnknownMethodNames() {
  static const std::vector<std::string>* names = new std::vector<std::string>{
      "turn_right", "turn_left", "rotate_by", "set_heading",
      "move_by",    "fly_relative", "move_to_position"};
  return *names;
}

std::string WriteReply(const Plan& plan, const ScriptStyle& style, const std::string& state_line) {
  Writer writer(plan, style);
  std::string preamble;
  switch (style.preamble % 3) {
    case 1:
      preamble = "Here is the Python code for the task.\n\n";
      break;
    case 2:
      preamble = "Below is the script; each action is one skill call.\n\n";
      break;
    default:
      break;
  }
  return absl::StrCat(preamble, "```python\n", writer.Script(state_line), "\n```\n");
}

}  // namespace uavfarm::synthetic
