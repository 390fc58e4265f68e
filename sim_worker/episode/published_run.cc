#include "sim_worker/episode/published_run.h"

#include <cmath>
#include <cstdlib>
#include <memory>
#include <optional>
#include <utility>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "base/angles.h"
#include "base/utf8.h"
#include "sim_worker/oracle/oracle.h"
#include "sim_worker/script/aw_binding.h"
#include "sim_worker/script/limits_proto.h"
#include "sim_worker/script/parser.h"
#include "sim_worker/script/session.h"
#include "sim_worker/skills/skills.h"

namespace uavfarm::episode {
namespace {

using script::ErrorType;
using script::RunResult;
using script::Session;
using script::Value;

constexpr double kPi = 3.14159265358979323846;

// Python's round() of a float to an int: halves to even.
long long Round(double x) { return std::isfinite(x) ? static_cast<long long>(std::nearbyint(x)) : 0; }
// Python's int % int and float % float (the result takes the divisor's sign).
long long IntMod(long long a, long long b) {
  long long r = a % b;
  return (r != 0 && ((r < 0) != (b < 0))) ? r + b : r;
}
double FloatMod(double a, double b) {
  double m = std::fmod(a, b);
  if (m != 0) {
    if ((b < 0) != (m < 0)) m += b;
  } else {
    m = std::copysign(0.0, b);
  }
  return m;
}
// CPython's math.degrees / math.radians.
double Degrees(double r) { return r * (180.0 / kPi); }
double Radians(double d) { return d * (kPi / 180.0); }

Value FloatList(const double* v, int n) { return Value::FloatList(std::vector<double>(v, v + n)); }
Value StateList(const v1::State& s) {
  return Value::FloatList({s.x(), s.y(), s.z(), s.yaw()});
}
Value StrList(const std::vector<std::string>& items) {
  std::vector<Value> values;
  for (const std::string& s : items) values.push_back(Value::Str(s));
  return Value::List(std::move(values));
}
Value Rows(const std::vector<std::vector<double>>& rows) {
  std::vector<Value> values;
  for (const auto& r : rows) values.push_back(Value::FloatList(r));
  return Value::List(std::move(values));
}

// The published function's local variables, as exec() sees them: bound ones are copied into
// the script's namespace before every exec, unbound ones deleted from it.
class FunctionLocals {
 public:
  explicit FunctionLocals(std::vector<std::string> names) : names_(std::move(names)) {
    values_.resize(names_.size());
  }
  void Bind(const std::string& name, Value v) {
    for (size_t i = 0; i < names_.size(); ++i) {
      if (names_[i] == name) {
        values_[i] = std::move(v);
        return;
      }
    }
  }
  void Unbind(const std::string& name) {
    for (size_t i = 0; i < names_.size(); ++i) {
      if (names_[i] == name) values_[i].reset();
    }
  }
  void SyncInto(Session* session) const {
    for (size_t i = 0; i < names_.size(); ++i) {
      if (values_[i].has_value()) {
        session->Set(names_[i], *values_[i]);
      } else {
        session->Delete(names_[i]);
      }
    }
  }

 private:
  std::vector<std::string> names_;
  std::vector<std::optional<Value>> values_;
};

std::string ErrorText(const script::ScriptError& e) {
  return absl::StrCat(script::ErrorTypeName(e.type), ": ", e.message);
}
bool IsNameError(ErrorType t) {
  return t == ErrorType::kNameError || t == ErrorType::kUnboundLocalError;
}

// One exec() unit's result.
enum class UnitResult { kOk, kSyntaxError, kError };

// One line the published way: `try: if code != "": exec(code); code = ""` then `exec(line)`,
// and on SyntaxError `code += line` — the pending text runs first, a line that does not compile
// joins it.
template <typename Exec>
UnitResult ExecLine(const std::string& line, std::string* pending, Exec& exec,
                    script::ScriptError* error) {
  UnitResult r = UnitResult::kOk;
  if (!pending->empty()) {
    r = exec(*pending, error);
    if (r == UnitResult::kOk) pending->clear();
  }
  if (r == UnitResult::kOk) r = exec(line, error);
  if (r == UnitResult::kSyntaxError) *pending += line;
  return r;
}

std::string PublishedSemanticStep(const double d[4], const v1::State& cur, bool body_frame,
                                  bool positions_3d, FunctionLocals* locals) {
  const double x = d[0], y = d[1], z = d[2], yaw = d[3];
  const long long xr = Round(x), yr = Round(y), zr = Round(z);
  const long long yaw_round = Round(yaw / 15) * 15;
  const double yaw_current = cur.yaw();
  const long long current_yaw_round = Round(yaw_current / 15) * 15;
  const double theta = Radians(-cur.yaw());
  const double xb = x * std::cos(theta) - y * std::sin(theta);
  const double yb = x * std::sin(theta) + y * std::cos(theta);
  const double zb = -z;
  const long long xbr = Round(xb), ybr = Round(yb), zbr = -zr;
  locals->Bind("x", Value::Float(x));
  locals->Bind("y", Value::Float(y));
  locals->Bind("z", Value::Float(z));
  locals->Bind("yaw", Value::Float(yaw));
  locals->Bind("x_round", Value::Int(xr));
  locals->Bind("y_round", Value::Int(yr));
  locals->Bind("z_round", Value::Int(zr));
  locals->Bind("yaw_round", Value::Int(yaw_round));
  locals->Bind("yaw_current", Value::Float(yaw_current));
  locals->Bind("current_yaw_round", Value::Int(current_yaw_round));
  locals->Bind("theta", Value::Float(theta));
  locals->Bind("x_body", Value::Float(xb));
  locals->Bind("y_body", Value::Float(yb));
  locals->Bind("z_body", Value::Float(zb));
  locals->Bind("x_body_round", Value::Int(xbr));
  locals->Bind("y_body_round", Value::Int(ybr));
  locals->Bind("z_body_round", Value::Int(zbr));

  if (xr == 0 && yr == 0 && zr != 0 && yaw_round == 0) {
    if (z > 12) return "Landing.";
    if (z < 0) return -zr == 2 ? "Take off." : absl::StrCat("Fly ", -zr, " meters up. ");
    if (z > 0 && z <= 15) return absl::StrCat("Fly ", zr, " meters down. ");
    return "";
  }
  if (std::llabs(yaw_round) > 20) {
    long long m = IntMod(yaw_round + 180, 360) - 180;
    if (m == -180) m = 180;
    if (m < 0) return absl::StrCat("Turn ", -m, " degrees counterclockwise. ");
    if (m > 0) return absl::StrCat("Turn ", m, " degrees clockwise. ");
    return "";
  }
  if (!((xr != 0 || yr != 0) && yaw_round == 0)) return "";
  if (!body_frame) {
    std::string orientation;
    if (current_yaw_round == 90) {
      orientation = "east";
    } else if (current_yaw_round == -90) {
      orientation = "west";
    } else if (current_yaw_round == -180 || current_yaw_round == 180) {
      orientation = "south";
    } else if (current_yaw_round == 0) {
      orientation = "north";
    } else {
      orientation = absl::StrCat(current_yaw_round, " degrees");
    }
    locals->Bind("orientation", Value::Str(orientation));
    auto by5 = [](double v) { return Round(v / 5) * 5; };
    const std::string at =
        positions_3d ? absl::StrCat(by5(cur.x()), ", ", by5(cur.y()), ", ", by5(cur.z()))
                     : absl::StrCat(by5(cur.x()), ", ", by5(cur.y()));
    std::string movement;
    if (std::llabs(xr) > 1 && std::llabs(yr) <= 1) {
      if (xr < 0) {
        movement = absl::StrCat("Fly ", -by5(static_cast<double>(xr)),
                                " meters South in the world axis while facing ", orientation,
                                ". The drone moves to[", at, "]. ");
      } else {
        movement = absl::StrCat("Fly ", by5(static_cast<double>(xr)),
                                " meters North in the world axis while facing ", orientation,
                                ". The drone moves to [", at, "]. ");
      }
    } else if (std::llabs(xr) <= 1 && std::llabs(yr) > 1) {
      if (yr < 0) {
        movement = absl::StrCat("Fly ", -by5(static_cast<double>(yr)),
                                " meters West in the world axis while facing ", orientation,
                                ". The drone moves to [", at, "]. ");
      } else {
        movement = absl::StrCat("Fly ", by5(static_cast<double>(yr)),
                                " meters East in the world axis while facing ", orientation,
                                ". The drone moves to [", at, "]. ");
      }
    } else {
      movement = absl::StrCat("The drone moves to [", Round(cur.x()), ", ", Round(cur.y()),
                              "] while facing ", orientation, ".");
    }
    locals->Bind("movement", Value::Str(movement));
    return movement;
  }
  if (zr == 0) {
    if (std::llabs(xbr) > 1 && std::llabs(ybr) <= 1) {
      if (xbr < 0) return absl::StrCat("Fly ", -xbr, " meters backward in drone's body frame. ");
      if (xbr > 0) return absl::StrCat("Fly ", xbr, " meters forward in drone's body frame. ");
    } else if (std::llabs(xbr) <= 1 && std::llabs(ybr) > 1) {
      if (ybr < 0) return absl::StrCat("Fly ", -ybr, " meters left in drone's body frame. ");
      if (ybr > 0) return absl::StrCat("Fly ", ybr, " meters right in drone's body frame. ");
    }
    return "";
  }
  const long long move = Round(std::pow(x * x + y * y + z * z, 0.5));
  locals->Bind("move", Value::Int(move));
  if (move > 15) return "Landing.";
  auto diagonal = [&](double across, const char* plane, const char* pos, const char* neg,
                      long long across_round) {
    // numpy: a zero divisor gives inf (atan -> 90 degrees), not ZeroDivisionError.
    const double ratio = std::abs(zb) / std::abs(across);
    const long long degree = Round(Degrees(std::atan(ratio)) / 15) * 15;
    locals->Bind("degree", Value::Int(degree));
    if (across_round == 0 || zbr == 0) return std::string();
    return absl::StrCat("Fly the drone in the ", zbr > 0 ? "top" : "bottom", "-",
                        across_round > 0 ? pos : neg, " direction at an angle of ", degree,
                        " degrees from the horizontal axis, in the ", plane,
                        " plane of drone's body frame for a distance of ", move, " meters. ");
  };
  if (xbr == 0) return diagonal(yb, "YZ", "right", "left", ybr);
  if (ybr == 0) return diagonal(xb, "XZ", "forward", "backward", xbr);
  return "";
}

std::string PublishedNumericalStep(const double d[4], int k, double state[4],
                                   FunctionLocals* locals) {
  long long xr = Round(d[0]), yr = Round(d[1]), zr = Round(d[2]);
  long long yaw_round = Round(d[3] / 15) * 15;
  if (std::llabs(xr) <= 1) xr = 0;
  if (std::llabs(yr) <= 1) yr = 0;
  yaw_round = IntMod(yaw_round + 180, 360) - 180;
  if (yaw_round == -180) yaw_round = 180;
  const long long diff[4] = {xr, yr, zr, yaw_round};
  std::vector<Value> diffs;
  for (int i = 0; i < 4; ++i) {
    state[i] += static_cast<double>(diff[i]);
    diffs.push_back(Value::Int(diff[i]));
  }
  locals->Bind("x", Value::Float(d[0]));
  locals->Bind("y", Value::Float(d[1]));
  locals->Bind("z", Value::Float(d[2]));
  locals->Bind("yaw", Value::Float(d[3]));
  locals->Bind("x_round", Value::Int(xr));
  locals->Bind("y_round", Value::Int(yr));
  locals->Bind("z_round", Value::Int(zr));
  locals->Bind("yaw_round", Value::Int(yaw_round));
  locals->Bind("differences", Value::List(std::move(diffs)));
  locals->Bind("state", FloatList(state, 4));
  if (zr == -2) return absl::StrCat(k, ", take off. ");
  return absl::StrCat(k, ", [", xr, ", ", yr, ", ", zr, ", ", yaw_round, "]. ");
}

// The units the script is exec'd in when line_by_line is off: its top-level statements.
struct ParsedScript {
  std::unique_ptr<script::Program> program;
  bool ok = false;
  script::ScriptError error;
};

ParsedScript ParseWhole(absl::string_view code) {
  script::ParseResult parsed = script::Parse(code);
  ParsedScript out;
  out.ok = parsed.ok;
  out.error = parsed.error;
  out.program = std::move(parsed.program);
  return out;
}

}  // namespace

std::string PublishedTaskLine(const v1::Task& task) {
  auto it = task.labels().find("published_line");
  return it != task.labels().end() ? it->second : absl::StrCat(task.text(), "\n");
}

std::vector<std::string> PySplitLines(absl::string_view text) {
  std::vector<std::string> lines;
  std::string current;
  size_t i = 0;
  auto flush = [&] {
    lines.push_back(current);
    current.clear();
  };
  while (i < text.size()) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c == '\r') {
      flush();
      i += (i + 1 < text.size() && text[i + 1] == '\n') ? 2 : 1;
      continue;
    }
    if (c == '\n' || c == 0x0b || c == 0x0c || c == 0x1c || c == 0x1d || c == 0x1e) {
      flush();
      ++i;
      continue;
    }
    // U+0085 (C2 85), U+2028 (E2 80 A8), U+2029 (E2 80 A9).
    if (c == 0xC2 && i + 1 < text.size() && static_cast<unsigned char>(text[i + 1]) == 0x85) {
      flush();
      i += 2;
      continue;
    }
    if (c == 0xE2 && i + 2 < text.size() && static_cast<unsigned char>(text[i + 1]) == 0x80 &&
        (static_cast<unsigned char>(text[i + 2]) == 0xA8 ||
         static_cast<unsigned char>(text[i + 2]) == 0xA9)) {
      flush();
      i += 3;
      continue;
    }
    current.push_back(text[i]);
    ++i;
  }
  if (!current.empty()) flush();
  return lines;
}

std::vector<std::string> PyReadLines(absl::string_view text) {
  // Text mode translates \r\n and \r to \n; readlines() splits after each \n.
  std::vector<std::string> lines;
  std::string current;
  for (size_t i = 0; i < text.size(); ++i) {
    char c = text[i];
    if (c == '\r') {
      if (i + 1 < text.size() && text[i + 1] == '\n') ++i;
      c = '\n';
    }
    current.push_back(c);
    if (c == '\n') {
      lines.push_back(current);
      current.clear();
    }
  }
  if (!current.empty()) lines.push_back(current);
  return lines;
}

// Long for a reason: one function, like NL_observation and numerical_observation in
// evaluate.py, so the two read side by side.
PublishedOutcome ObservePublished(absl::string_view code, const v1::Task& task,
                                  PublishedFormat format, const PublishedBehaviour& b,
                                  const script::Limits& limits, script::SkillHost* host,
                                  const StateFn& state) {
  PublishedOutcome out;
  Session session(limits, host,
                  b.exec_namespace ? script::ExecScope::kFunctionLocals : script::ExecScope::kModule);
  // evaluate.py's module globals hold `math` (the script sees it without an import).
  if (b.exec_namespace) session.SetGlobal("math", Session::MathModule());
  const bool semantic = format == PublishedFormat::kSemantic;
  FunctionLocals locals(
      semantic ? std::vector<std::string>{"response", "task_prompt", "description", "shape",
                                          "code", "action_idx", "reset_height", "idx", "line",
                                          "last_state", "e", "current_state", "differences", "x",
                                          "y", "z", "yaw", "x_round", "y_round", "z_round",
                                          "yaw_round", "yaw_current", "current_yaw_round",
                                          "theta", "x_body", "y_body", "z_body", "x_body_round",
                                          "y_body_round", "z_body_round", "orientation",
                                          "movement", "move", "degree"}
               : std::vector<std::string>{"response", "observation", "code", "action_idx",
                                          "state", "idx", "line", "last_state", "e",
                                          "description", "current_state", "differences", "x",
                                          "y", "z", "yaw", "x_round", "y_round", "z_round",
                                          "yaw_round"});
  const bool body_frame = absl::StrContains(task.text(), "drone's body frame");
  std::string text;
  std::string pending;
  int action_idx = 1;
  double numerical_state[4] = {0, 0, 0, 0};
  locals.Bind("response", Value::Str(std::string(code)));
  if (semantic) {
    locals.Bind("task_prompt", Value::Str(PublishedTaskLine(task)));
    locals.Bind("shape", Value::Str(""));
    locals.Bind("reset_height", Value::Int(-10));
  } else {
    locals.Bind("state", FloatList(numerical_state, 4));
  }
  auto bind_progress = [&] {
    locals.Bind(semantic ? "description" : "observation", Value::Str(text));
    locals.Bind("code", Value::Str(pending));
    locals.Bind("action_idx", Value::Int(action_idx));
  };
  auto exec = [&](const std::string& source, script::ScriptError* error) {
    if (b.exec_namespace) {
      bind_progress();
      locals.SyncInto(&session);
    }
    RunResult r = session.Exec(source);
    if (r.ok) return UnitResult::kOk;
    if (script::IsSyntaxError(r.error.type)) return UnitResult::kSyntaxError;
    *error = r.error;
    return UnitResult::kError;
  };
  auto observe_unit = [&](const v1::State& last) {
    const v1::State cur = state();
    locals.Bind("current_state", StateList(cur));
    double d[4] = {cur.x() - last.x(), cur.y() - last.y(), cur.z() - last.z(),
                   cur.yaw() - last.yaw()};
    if (!b.raw_yaw) d[3] = scoring::WrapYawDeg(d[3]);
    locals.Bind("differences", FloatList(d, 4));
    if (!(std::abs(d[0]) > 2 || std::abs(d[1]) > 2 || std::abs(d[2]) > 1 || std::abs(d[3]) > 20)) {
      return;
    }
    if (semantic) {
      text += absl::StrCat("Action ", action_idx, ": ");
      ++action_idx;
      text += PublishedSemanticStep(d, cur, body_frame, !b.positions_2d, &locals);
    } else {
      text += PublishedNumericalStep(d, action_idx, numerical_state, &locals);
      ++action_idx;
    }
  };
  // Returns false when the run ended (observation final or crashed).
  auto handle_error = [&](const script::ScriptError& e) {
    if (IsNameError(e.type)) {
      out.observation = absl::StrCat("NameError occurred: ", " ", e.message);
      return false;
    }
    out.crashed = true;
    out.crash = ErrorText(e);
    return false;
  };

  if (b.line_by_line) {
    const std::vector<std::string> lines = PySplitLines(code);
    for (size_t idx = 0; idx < lines.size(); ++idx) {
      const std::string& line = lines[idx];
      locals.Bind("idx", Value::Int(static_cast<int64_t>(idx)));
      locals.Bind("line", Value::Str(line));
      const v1::State last = state();
      locals.Bind("last_state", StateList(last));
      script::ScriptError error;
      const UnitResult r = ExecLine(line, &pending, exec, &error);
      if (r == UnitResult::kError) {
        if (!handle_error(error)) return out;
      }
      observe_unit(last);
    }
    out.observation = text;
    return out;
  }

  // Corrected execution: the script parsed whole, run one top-level statement at a time.
  ParsedScript parsed = ParseWhole(code);
  if (!parsed.ok) {
    out.observation = absl::StrCat(semantic ? "Action 1: Error in executing the script with error message "
                                            : "1, error in executing the script with error message ",
                                   ErrorText(parsed.error), ". ");
    return out;
  }
  for (size_t i = 0; i < parsed.program->body.size(); ++i) {
    locals.Bind("idx", Value::Int(static_cast<int64_t>(i)));
    const v1::State last = state();
    locals.Bind("last_state", StateList(last));
    if (b.exec_namespace) {
      bind_progress();
      locals.SyncInto(&session);
    }
    RunResult r = session.ExecStatements(*parsed.program, i, i + 1);
    observe_unit(last);
    if (!r.ok) {
      text += semantic ? absl::StrCat("Action ", action_idx, ": Error in executing line ",
                                      r.error.line,
                                      " with error message ", ErrorText(r.error), ". ")
                       : absl::StrCat(action_idx, ", error in executing line ",
                                      r.error.line, " with error message ", ErrorText(r.error),
                                      ". ");
      break;
    }
  }
  out.observation = text;
  return out;
}

// Long for a reason: one function, like evaluate_task in evaluate.py, so the two read side by
// side.
PublishedOutcome ScorePublished(absl::string_view code, const v1::Task& task,
                                const PublishedBehaviour& b, const scoring::Preset& preset,
                                const ScorerContext& context, const script::Limits& limits,
                                script::SkillHost* host, const StateFn& state) {
  PublishedOutcome out;
  Session session(limits, host,
                  b.exec_namespace ? script::ExecScope::kFunctionLocals : script::ExecScope::kModule);
  if (b.exec_namespace) session.SetGlobal("math", Session::MathModule());
  FunctionLocals locals({"task_name", "method", "file", "tasks", "len_tasks", "lines", "changes",
                         "state_changes", "seperate", "idx", "state_change", "code",
                         "len_state_changes", "index", "success", "overall_completeness",
                         "overall_success", "i", "line", "initial_state", "current_state",
                         "differences", "check_equality", "completeness", "result", "repeat",
                         "now"});
  // The ground truth as evaluate_task holds it: rows [1, dx, dy, dz, dyaw], then the separator.
  std::vector<std::vector<double>> rows;
  for (const v1::Action& a : task.ground_truth()) rows.push_back({1, a.dx(), a.dy(), a.dz(), a.dyaw()});
  std::vector<std::vector<double>> changes = rows;
  changes.push_back({2, 2, 2, 2, 2});
  const std::string log = absl::StrCat(code, "\n\n---------\n");
  const std::vector<std::string> log_lines = PyReadLines(log);
  locals.Bind("task_name", Value::Str(context.task_set));
  locals.Bind("method", Value::Str(context.method));
  locals.Bind("file", Value());  // A closed file object in Python.
  locals.Bind("tasks", StrList({PublishedTaskLine(task)}));
  locals.Bind("len_tasks", Value::Int(1));
  locals.Bind("lines", StrList(log_lines));
  locals.Bind("changes", Rows(changes));
  locals.Bind("state_changes", Value::List({Rows(rows)}));
  locals.Bind("seperate", Value::Int(static_cast<int64_t>(changes.size())));
  locals.Bind("state_change", Rows(rows));
  locals.Bind("len_state_changes", Value::Int(1));
  locals.Bind("overall_completeness", Value::Int(0));
  locals.Bind("overall_success", Value::Int(0));
  locals.Bind("i", Value::Int(0));
  const size_t n = rows.size();
  out.expected = static_cast<int>(n);
  size_t index = 0;
  int success = 0;
  std::string pending;
  auto exec = [&](const std::string& source, script::ScriptError* error) {
    if (b.exec_namespace) {
      locals.Bind("code", Value::Str(pending));
      locals.Bind("index", Value::Int(static_cast<int64_t>(index)));
      locals.Bind("success", Value::Int(success));
      locals.SyncInto(&session);
    }
    RunResult r = session.Exec(source);
    if (r.ok) return UnitResult::kOk;
    if (script::IsSyntaxError(r.error.type)) return UnitResult::kSyntaxError;
    *error = r.error;
    return UnitResult::kError;
  };
  auto score_unit = [&](const v1::State& initial) {
    if (!(n > index)) return;
    const v1::State cur = state();
    locals.Bind("current_state", StateList(cur));
    double d[4] = {cur.x() - initial.x(), cur.y() - initial.y(), cur.z() - initial.z(),
                   cur.yaw() - initial.yaw()};
    d[3] = FloatMod(d[3] + 180, 360) - 180;
    locals.Bind("differences", FloatList(d, 4));
    if (!(std::abs(d[0]) > preset.detect_xy_m || std::abs(d[1]) > preset.detect_xy_m ||
          std::abs(d[2]) > preset.detect_z_m || std::abs(d[3]) > preset.detect_yaw_deg)) {
      return;
    }
    v1::Action detected;
    bool hit;
    const std::vector<double>& gt = rows[index];
    if (b.published_comparison) {
      if (Round(std::abs(d[3]) / 10) == 18) d[3] = 180;
      const double check[4] = {d[0] - gt[1], d[1] - gt[2], d[2] - gt[3], d[3] - gt[4]};
      locals.Bind("check_equality", FloatList(check, 4));
      hit = std::abs(check[0]) < preset.tolerance_m && std::abs(check[1]) < preset.tolerance_m &&
            std::abs(check[2]) < preset.tolerance_m && std::abs(check[3]) < preset.tolerance_deg;
    } else {
      v1::Action expected;
      expected.set_dx(gt[1]);
      expected.set_dy(gt[2]);
      expected.set_dz(gt[3]);
      expected.set_dyaw(gt[4]);
      v1::Action a;
      a.set_dx(d[0]);
      a.set_dy(d[1]);
      a.set_dz(d[2]);
      a.set_dyaw(d[3]);
      const double check[4] = {d[0] - gt[1], d[1] - gt[2], d[2] - gt[3], d[3] - gt[4]};
      locals.Bind("check_equality", FloatList(check, 4));
      hit = scoring::ActionMatches(a, expected, preset);
    }
    detected.set_dx(d[0]);
    detected.set_dy(d[1]);
    detected.set_dz(d[2]);
    detected.set_dyaw(d[3]);
    out.detected.push_back(detected);
    if (hit) ++success;
    if (n > 1 || !b.single_action_sum) {
      ++index;
    } else {
      index = 0;
    }
  };
  auto crash = [&](const script::ScriptError& e) {
    out.crashed = true;
    out.crash = ErrorText(e);
    out.correct = 0;
    out.completeness = 0;
    out.success = false;
    return out;
  };

  if (b.line_by_line) {
    for (size_t idx = 0; idx < log_lines.size(); ++idx) {
      const std::string& line = log_lines[idx];
      locals.Bind("idx", Value::Int(static_cast<int64_t>(idx)));
      locals.Bind("line", Value::Str(line));
      if (line == "---------\n") break;
      if (line == "python\n") continue;
      if (line == "None\n") {
        success = 0;
        continue;
      }
      const v1::State initial = state();
      locals.Bind("initial_state", StateList(initial));
      script::ScriptError error;
      const UnitResult r = ExecLine(line, &pending, exec, &error);
      if (r == UnitResult::kError) return crash(error);
      score_unit(initial);
    }
  } else {
    ParsedScript parsed = ParseWhole(code);
    if (parsed.ok) {
      for (size_t i = 0; i < parsed.program->body.size(); ++i) {
        const v1::State initial = state();
        locals.Bind("initial_state", StateList(initial));
        if (b.exec_namespace) {
          locals.Bind("code", Value::Str(""));
          locals.Bind("index", Value::Int(static_cast<int64_t>(index)));
          locals.Bind("success", Value::Int(success));
          locals.SyncInto(&session);
        }
        RunResult r = session.ExecStatements(*parsed.program, i, i + 1);
        score_unit(initial);
        if (!r.ok) break;
      }
    }
  }
  out.correct = success;
  out.completeness = n == 0 ? 1.0 : static_cast<double>(success) / static_cast<double>(n);
  out.success = out.completeness == 1;
  return out;
}

absl::StatusOr<PublishedFlight> FlyPublished(absl::string_view code, const v1::Task& task,
                                             const v1::SimSettings& settings,
                                             const v1::ScriptLimits& limits,
                                             const PublishedBehaviour& behaviour, bool observe,
                                             PublishedFormat format, const scoring::Preset& preset,
                                             const ScorerContext& context) {
  std::vector<v1::SceneObject> scene(task.scene().begin(), task.scene().end());
  const v1::State start = skills::TaskStart(task);
  absl::StatusOr<std::unique_ptr<skills::Drone>> drone =
      skills::Drone::Create(settings, start, task.start_airborne(), std::move(scene));
  if (!drone.ok()) return drone.status();
  skills::Drone* d = drone->get();
  script::DroneSkillHost host(d);
  // What aw.get_state() reads between lines: the last observation the flight made.
  StateFn state = [d, start]() {
    const v1::Trace& t = d->trace();
    v1::State s = t.calls_size() > 0 ? t.calls(t.calls_size() - 1).after() : start;
    s.set_yaw(base::WrapDeg180(s.yaw()));  // As the AirSim wrapper reports it.
    return s;
  };
  const script::Limits script_limits = script::LimitsFromProto(limits);
  PublishedFlight flight;
  flight.outcome = observe ? ObservePublished(code, task, format, behaviour, script_limits, &host, state)
                           : ScorePublished(code, task, behaviour, preset, context, script_limits,
                                            &host, state);
  flight.trace = d->Trace();
  if (flight.outcome.crashed) {
    flight.trace.set_error(base::ToValidUtf8(
        absl::StrCat(flight.outcome.crash, " (the published code would have stopped here)")));
  }
  return flight;
}

}  // namespace uavfarm::episode
