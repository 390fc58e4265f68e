#include "sim_worker/observe/render.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/synchronization/mutex.h"
#include "base/angles.h"
#include "sim_worker/observe/segmentation.h"

namespace uavfarm::observe {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Python's `a % b` for ints (the result takes the sign of b).
long long PyMod(long long a, long long b) {
  long long r = a % b;
  return (r != 0 && ((r < 0) != (b < 0))) ? r + b : r;
}

// A turn rounded to 15 degrees and mapped to (-180, 180], as the published code does.
long long RoundedTurn(double dyaw) {
  long long r = PyRound(dyaw / 15) * 15;
  long long m = PyMod(r + 180, 360) - 180;
  return m == -180 ? 180 : m;
}

// The index into `actions` of the action whose skill call raised the trace's error, or -1.
int FailingCall(const v1::Trace& trace) {
  for (int i = trace.calls_size() - 1; i >= 0; --i) {
    if (!trace.calls(i).error().empty()) return i;
  }
  return -1;
}

std::string ErrorMessage(const v1::Trace& trace) {
  if (!trace.error().empty()) return trace.error();
  int call = FailingCall(trace);
  return call >= 0 ? trace.calls(call).error() : "";
}

// Renders per-action text and places the error entry; `entry(k, action)` renders one action,
// `error_entry(k, site, message, attached)` the error text (attached: appended to action k).
template <typename EntryFn, typename ErrorFn>
std::string RenderEntries(const std::vector<v1::DetectedAction>& actions, const v1::Trace& trace,
                          EntryFn entry, ErrorFn error_entry) {
  const std::string message = ErrorMessage(trace);
  const int failing_call = message.empty() ? -1 : FailingCall(trace);
  std::string out;
  bool error_done = message.empty();
  for (size_t i = 0; i < actions.size(); ++i) {
    const int k = static_cast<int>(i) + 1;
    out += entry(k, actions[i]);
    if (!error_done && failing_call >= 0 && actions[i].skill_call_index() == failing_call) {
      out += error_entry(k, ErrorSite(trace), message, true);
      error_done = true;
    }
  }
  if (!error_done) {
    out += error_entry(static_cast<int>(actions.size()) + 1, ErrorSite(trace), message, false);
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// semantic/published

std::string PublishedOrientation(long long yaw_round) {
  if (yaw_round == 90) return "east";
  if (yaw_round == -90) return "west";
  if (yaw_round == 180 || yaw_round == -180) return "south";
  if (yaw_round == 0) return "north";
  return absl::StrCat(yaw_round, " degrees");
}

std::string PublishedAction(const v1::DetectedAction& a, bool body_frame) {
  const double x = a.transition().dx();
  const double y = a.transition().dy();
  const double z = a.transition().dz();
  const long long xr = PyRound(x), yr = PyRound(y), zr = PyRound(z);
  const long long yaw_round = PyRound(a.transition().dyaw() / 15) * 15;
  const double current_yaw = base::WrapDeg180(a.after().yaw());  // As the wrapper reports it.
  const long long current_yaw_round = PyRound(current_yaw / 15) * 15;
  const double theta = -current_yaw * kPi / 180;
  const double xb = x * std::cos(theta) - y * std::sin(theta);
  const double yb = x * std::sin(theta) + y * std::cos(theta);
  const double zb = -z;
  const long long xbr = PyRound(xb), ybr = PyRound(yb), zbr = -zr;

  if (xr == 0 && yr == 0 && zr != 0 && yaw_round == 0) {
    if (z > 12) return "Landing.";
    if (z < 0) return -zr == 2 ? "Take off." : absl::StrCat("Fly ", -zr, " meters up. ");
    if (z <= 15) return absl::StrCat("Fly ", zr, " meters down. ");
    return "";
  }
  if (std::llabs(yaw_round) > 20) {
    const long long m = RoundedTurn(a.transition().dyaw());
    if (m < 0) return absl::StrCat("Turn ", -m, " degrees counterclockwise. ");
    if (m > 0) return absl::StrCat("Turn ", m, " degrees clockwise. ");
    return "";
  }
  if ((xr != 0 || yr != 0) && yaw_round == 0) {
    if (!body_frame) {
      const std::string facing = PublishedOrientation(current_yaw_round);
      const long long px = PyRound(a.after().x() / 5) * 5;
      const long long py = PyRound(a.after().y() / 5) * 5;
      auto by5 = [](long long v) { return PyRound(static_cast<double>(v) / 5) * 5; };
      if (std::llabs(xr) > 1 && std::llabs(yr) <= 1) {
        // The published text has no space in "moves to[" for South; kept as published.
        if (xr < 0) {
          return absl::StrCat("Fly ", -by5(xr), " meters South in the world axis while facing ",
                              facing, ". The drone moves to[", px, ", ", py, "]. ");
        }
        return absl::StrCat("Fly ", by5(xr), " meters North in the world axis while facing ",
                            facing, ". The drone moves to [", px, ", ", py, "]. ");
      }
      if (std::llabs(xr) <= 1 && std::llabs(yr) > 1) {
        if (yr < 0) {
          return absl::StrCat("Fly ", -by5(yr), " meters West in the world axis while facing ",
                              facing, ". The drone moves to [", px, ", ", py, "]. ");
        }
        return absl::StrCat("Fly ", by5(yr), " meters East in the world axis while facing ",
                            facing, ". The drone moves to [", px, ", ", py, "]. ");
      }
      return absl::StrCat("The drone moves to [", PyRound(a.after().x()), ", ",
                          PyRound(a.after().y()), "] while facing ", facing, ".");
    }
    if (zr == 0) {
      if (std::llabs(xbr) > 1 && std::llabs(ybr) <= 1) {
        if (xbr < 0) return absl::StrCat("Fly ", -xbr, " meters backward in drone's body frame. ");
        return absl::StrCat("Fly ", xbr, " meters forward in drone's body frame. ");
      }
      if (std::llabs(xbr) <= 1 && std::llabs(ybr) > 1) {
        if (ybr < 0) return absl::StrCat("Fly ", -ybr, " meters left in drone's body frame. ");
        return absl::StrCat("Fly ", ybr, " meters right in drone's body frame. ");
      }
      return "";
    }
    const long long move = PyRound(std::sqrt(x * x + y * y + z * z));
    if (move > 15) return "Landing.";
    auto diagonal = [&](absl::string_view direction, double across, absl::string_view plane) {
      long long degree = PyRound(std::atan(std::abs(zb) / std::abs(across)) * 180 / kPi / 15) * 15;
      return absl::StrCat("Fly the drone in the ", direction, " direction at an angle of ", degree,
                          " degrees from the horizontal axis, in the ", plane,
                          " plane of drone's body frame for a distance of ", move, " meters. ");
    };
    if (xbr == 0) {
      if (ybr == 0 || zbr == 0) return "";
      const std::string direction =
          absl::StrCat(zbr > 0 ? "top" : "bottom", "-", ybr > 0 ? "right" : "left");
      return diagonal(direction, yb, "YZ");
    }
    if (ybr == 0) {
      if (zbr == 0) return "";
      const std::string direction =
          absl::StrCat(zbr > 0 ? "top" : "bottom", "-", xbr > 0 ? "forward" : "backward");
      return diagonal(direction, xb, "XZ");
    }
    return "";
  }
  return "";
}

class PublishedSemanticRenderer : public ObservationRenderer {
 public:
  std::string name() const override { return "semantic/published"; }
  std::string Render(const std::vector<v1::DetectedAction>& actions, const v1::Trace& trace,
                     const v1::Task& task) const override {
    const bool body_frame = absl::StrContains(task.text(), "drone's body frame");
    return RenderEntries(
        actions, trace,
        [&](int k, const v1::DetectedAction& a) {
          return absl::StrCat("Action ", k, ": ", PublishedAction(a, body_frame));
        },
        [](int k, const std::string& site, const std::string& message, bool attached) {
          std::string text =
              absl::StrCat("Error in executing ", site, " with error message ", message, ". ");
          return attached ? text : absl::StrCat("Action ", k, ": ", text);
        });
  }
};

// ---------------------------------------------------------------------------------------------
// semantic/paper

// "-11.5", "5", "0": one decimal, trailing ".0" dropped, no negative zero.
std::string Coordinate(double v) {
  double r = std::round(v * 10) / 10;
  if (r == 0) r = 0;
  if (r == std::floor(r)) return absl::StrCat(static_cast<long long>(r));
  return absl::StrFormat("%.1f", r);
}

std::string PaperHeading(double yaw) {
  const double y = base::WrapDeg360(yaw);
  static const char* const kNames[] = {"North", "East", "South", "West"};
  for (int i = 0; i < 5; ++i) {
    if (std::abs(y - 90.0 * i) <= 7.5) return kNames[i % 4];
  }
  return absl::StrCat(PyRound(y), " degrees");
}

std::string PaperAction(const v1::DetectedAction& a) {
  const v1::Action& t = a.transition();
  const v1::State& s = a.after();
  const std::string at =
      absl::StrCat("[", Coordinate(s.x()), ", ", Coordinate(s.y()), ", ", Coordinate(s.z()), "]");
  if (a.kind() == "takeoff") return absl::StrCat("Take off, the UAV moves to ", at, ".");
  if (a.kind() == "land") return absl::StrCat("Land, the UAV moves to ", at, ".");
  std::vector<std::string> parts;
  auto axis = [&](double d, const char* positive, const char* negative) {
    long long m = PyRound(std::abs(d));
    if (m > 0) parts.push_back(absl::StrCat(m, " meters ", d > 0 ? positive : negative));
  };
  axis(t.dx(), "North", "South");
  axis(t.dy(), "East", "West");
  axis(t.dz(), "Down", "Up");
  std::string text;
  const long long turn = PyRound(t.dyaw());
  if (turn != 0 && std::abs(t.dyaw()) > 1) {
    text = absl::StrCat("Rotate ", std::llabs(turn), " degrees ",
                        turn > 0 ? "clockwise" : "counterclockwise", " in yaw");
    if (parts.empty()) return absl::StrCat(text, ", the UAV now faces ", PaperHeading(s.yaw()), ".");
    text += " and ";
  }
  if (parts.empty()) return absl::StrCat("Hold while facing ", PaperHeading(s.yaw()), ".");
  std::string move = "Move ";
  for (size_t i = 0; i < parts.size(); ++i) {
    if (i > 0) move += i + 1 == parts.size() ? " and " : ", ";
    move += parts[i];
  }
  if (!text.empty()) move[0] = 'm';
  return absl::StrCat(text, move, " while facing ", PaperHeading(s.yaw()), ", the UAV moves to ",
                      at, ".");
}

class PaperSemanticRenderer : public ObservationRenderer {
 public:
  std::string name() const override { return "semantic/paper"; }
  std::string Render(const std::vector<v1::DetectedAction>& actions, const v1::Trace& trace,
                     const v1::Task&) const override {
    std::string out = RenderEntries(
        actions, trace,
        [](int k, const v1::DetectedAction& a) {
          return absl::StrCat("Action ", k, ": ", PaperAction(a), "\n");
        },
        [](int k, const std::string& site, const std::string& message, bool attached) {
          // One entry per line, so an error attached to action k gets its own "Action k:" line.
          (void)attached;
          return absl::StrCat("Action ", k, ": Error in executing ", site, " with error message ",
                              message, ".\n");
        });
    while (!out.empty() && (out.back() == '\n' || out.back() == ' ')) out.pop_back();
    return out;
  }
};

// ---------------------------------------------------------------------------------------------
// numerical

class NumericalRenderer : public ObservationRenderer {
 public:
  std::string name() const override { return "numerical"; }
  std::string Render(const std::vector<v1::DetectedAction>& actions, const v1::Trace& trace,
                     const v1::Task&) const override {
    return RenderEntries(
        actions, trace,
        [](int k, const v1::DetectedAction& a) {
          const v1::Action& t = a.transition();
          long long xr = PyRound(t.dx()), yr = PyRound(t.dy()), zr = PyRound(t.dz());
          // The published code zeroes |dx|, |dy| <= 1 as simulator drift.
          if (std::llabs(xr) <= 1) xr = 0;
          if (std::llabs(yr) <= 1) yr = 0;
          if (zr == -2) return absl::StrCat(k, ", take off. ");
          return absl::StrCat(k, ", [", xr, ", ", yr, ", ", zr, ", ", RoundedTurn(t.dyaw()),
                              "]. ");
        },
        [](int k, const std::string& site, const std::string& message, bool attached) {
          std::string text =
              absl::StrCat("error in executing ", site, " with error message ", message, ". ");
          return attached ? text : absl::StrCat(k, ", ", text);
        });
  }
};

struct Registry {
  absl::Mutex mu;
  std::map<std::string, std::unique_ptr<ObservationRenderer>, std::less<>> renderers;
  Registry() {
    for (auto* r : std::initializer_list<ObservationRenderer*>{
             new PublishedSemanticRenderer, new PaperSemanticRenderer, new NumericalRenderer}) {
      renderers.emplace(r->name(), std::unique_ptr<ObservationRenderer>(r));
    }
  }
};

Registry& GetRegistry() {
  static Registry* registry = new Registry;  // Never destroyed: lookups may run at exit.
  return *registry;
}

}  // namespace

long long PyRound(double x) {
  if (!std::isfinite(x)) return 0;
  // nearbyint rounds halves to even under the default rounding mode, like Python's round().
  return static_cast<long long>(std::nearbyint(x));
}

scoring::Preset ObservationDetection() {
  scoring::Preset p;
  p.name = "published-observation";
  p.tolerance_m = 1.5;
  p.tolerance_deg = 6;
  p.detect_xy_m = 2;
  p.detect_z_m = 1;
  p.detect_yaw_deg = 20;
  return p;
}

scoring::Preset ObservationRenderer::Detection() const { return ObservationDetection(); }

std::string ErrorSite(const v1::Trace& trace) {
  if (ErrorMessage(trace).empty()) return "";
  const int call = FailingCall(trace);
  if (call >= 0) {
    const v1::SkillCall& c = trace.calls(call);
    if (trace.error_line() == 0 || c.line() == 0 || c.line() == trace.error_line()) {
      return absl::StrCat("aw.", c.name(), "(", c.args(), ")");
    }
  }
  if (trace.error_line() > 0) return absl::StrCat("line ", trace.error_line());
  return "the script";
}

const ObservationRenderer* FindRenderer(absl::string_view name) {
  Registry& r = GetRegistry();
  absl::MutexLock lock(&r.mu);
  auto it = r.renderers.find(name);
  return it == r.renderers.end() ? nullptr : it->second.get();
}

std::vector<std::string> RendererNames() {
  Registry& r = GetRegistry();
  absl::MutexLock lock(&r.mu);
  std::vector<std::string> names;
  for (const auto& [name, renderer] : r.renderers) names.push_back(name);
  return names;
}

absl::Status RegisterRenderer(std::unique_ptr<ObservationRenderer> renderer) {
  if (renderer == nullptr) return absl::InvalidArgumentError("RegisterRenderer: null renderer");
  Registry& r = GetRegistry();
  absl::MutexLock lock(&r.mu);
  const std::string name = renderer->name();
  if (name.empty()) return absl::InvalidArgumentError("RegisterRenderer: empty name");
  if (!r.renderers.emplace(name, std::move(renderer)).second) {
    return absl::AlreadyExistsError(absl::StrCat("renderer '", name, "' is already registered"));
  }
  return absl::OkStatus();
}

std::string RenderTrace(const ObservationRenderer& renderer, const v1::Trace& trace,
                        const v1::Task& task) {
  return renderer.Render(DetectActions(trace, renderer.Detection()), trace, task);
}

}  // namespace uavfarm::observe
