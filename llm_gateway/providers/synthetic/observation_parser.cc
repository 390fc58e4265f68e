#include "llm_gateway/providers/synthetic/observation_parser.h"

#include <cmath>
#include <algorithm>
#include <cstdlib>
#include <map>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/strip.h"
#include "base/angles.h"

namespace uavfarm::synthetic {
namespace {

struct Tok {
  enum Type { kWord, kNum, kPunct } type;
  std::string s;
  double v = 0;
  size_t begin = 0, end = 0;  // Byte range in the text.
};

bool IsAlpha(char c) { return c >= 'a' && c <= 'z'; }
bool IsDigit(char c) { return c >= '0' && c <= '9'; }

std::vector<Tok> Tokenize(const std::string& t) {
  std::vector<Tok> out;
  size_t i = 0;
  while (i < t.size()) {
    const char c = t[i];
    if (IsAlpha(c)) {
      size_t j = i + 1;
      while (j < t.size() && (IsAlpha(t[j]) || ((t[j] == '-' || t[j] == '\'') && j + 1 < t.size() &&
                                                IsAlpha(t[j + 1])))) {
        ++j;
      }
      out.push_back({Tok::kWord, t.substr(i, j - i), 0, i, j});
      i = j;
      continue;
    }
    const bool sign = (c == '-' || c == '+') && i + 1 < t.size() && IsDigit(t[i + 1]) &&
                      (i == 0 || !(IsAlpha(t[i - 1]) || IsDigit(t[i - 1])));
    if (IsDigit(c) || sign) {
      size_t j = i + (sign ? 1 : 0);
      while (j < t.size() && IsDigit(t[j])) ++j;
      if (j + 1 < t.size() && t[j] == '.' && IsDigit(t[j + 1])) {
        ++j;
        while (j < t.size() && IsDigit(t[j])) ++j;
      }
      Tok tok{Tok::kNum, t.substr(i, j - i), 0, i, j};
      tok.v = std::strtod(tok.s.c_str(), nullptr);
      out.push_back(tok);
      i = j;
      continue;
    }
    if (c == '.' || c == ',' || c == ':' || c == '[' || c == ']' || c == ';' || c == '(' ||
        c == ')' || c == '!' || c == '?') {
      out.push_back({Tok::kPunct, std::string(1, c), 0, i, i + 1});
    }
    ++i;
  }
  return out;
}

bool Is(const Tok& t, absl::string_view w) { return t.type != Tok::kNum && t.s == w; }
bool IsNum(const Tok& t) { return t.type == Tok::kNum; }
bool IsInteger(const Tok& t) {
  return t.type == Tok::kNum && t.s.find('.') == std::string::npos && t.s[0] != '-' &&
         t.s[0] != '+';
}

double Wrap360(double deg) { return base::WrapDeg360(deg); }
// Through [0, 360) first, as this parser always has: a negative angle comes out rounded to
// 360's grid (2^-44), so the actions it reads stay bit-identical to earlier versions.
double Wrap180(double deg) { return base::WrapDeg180(base::WrapDeg360(deg)); }

std::optional<double> HeadingWord(const std::string& w) {
  static const std::map<std::string, double>* kHeadings = new std::map<std::string, double>{
      {"north", 0},       {"east", 90},       {"south", 180},     {"west", 270},
      {"northeast", 45},  {"north-east", 45}, {"southeast", 135}, {"south-east", 135},
      {"southwest", 225}, {"south-west", 225}, {"northwest", 315}, {"north-west", 315}};
  auto it = kHeadings->find(w);
  if (it == kHeadings->end()) return std::nullopt;
  return it->second;
}

bool IsUnit(const Tok& t) {
  return Is(t, "meters") || Is(t, "meter") || Is(t, "metres") || Is(t, "metre") || Is(t, "m");
}
bool IsDegreeWord(const Tok& t) { return Is(t, "degrees") || Is(t, "degree") || Is(t, "deg"); }

bool IsMoveVerb(const Tok& t) {
  static const char* kVerbs[] = {"fly",   "flies",  "flew",   "flying", "flown", "move",
                                 "moves", "moved",  "moving", "go",     "goes",  "went",
                                 "shift", "shifts", "travel", "travels", "heads", "head"};
  for (const char* v : kVerbs) {
    if (Is(t, v)) return true;
  }
  return false;
}
int VerticalVerb(const Tok& t) {  // -1 climb (up), +1 descend, 0 none.
  static const char* kUp[] = {"ascend", "ascends", "ascended", "climb", "climbs", "climbed", "rise",
                              "rises"};
  static const char* kDown[] = {"descend", "descends", "descended", "drop", "drops", "lower",
                                "lowers"};
  for (const char* v : kUp) {
    if (Is(t, v)) return -1;
  }
  for (const char* v : kDown) {
    if (Is(t, v)) return 1;
  }
  return 0;
}
bool IsTurnVerb(const Tok& t) {
  static const char* kVerbs[] = {"turn",    "turns",   "turned",   "turning", "rotate",
                                 "rotates", "rotated", "rotating", "rotation", "yaw",
                                 "yaws",    "yawed"};
  for (const char* v : kVerbs) {
    if (Is(t, v)) return true;
  }
  return false;
}
int TurnSign(const Tok& t) {
  if (Is(t, "clockwise") || Is(t, "right") || Is(t, "cw")) return 1;
  if (Is(t, "counterclockwise") || Is(t, "counter-clockwise") || Is(t, "anticlockwise") ||
      Is(t, "anti-clockwise") || Is(t, "left") || Is(t, "ccw")) {
    return -1;
  }
  return 0;
}
bool IsFiller(const Tok& t) {
  return Is(t, "in") || Is(t, "the") || Is(t, "to") || Is(t, "towards") || Is(t, "toward") ||
         Is(t, "of") || Is(t, "a") || Is(t, "direction") || Is(t, "drone's") || Is(t, "its");
}

// A direction word: world unit vector (frame 'w') or body (frame 'b': forward, right, down).
struct Dir {
  char frame;
  double x, y, z;
};
std::optional<Dir> Direction(const Tok& t) {
  if (t.type == Tok::kNum) return std::nullopt;
  if (std::optional<double> h = HeadingWord(t.s)) {
    const double r = *h * M_PI / 180.0;
    return Dir{'w', std::round(std::cos(r) * 1e9) / 1e9, std::round(std::sin(r) * 1e9) / 1e9, 0};
  }
  if (t.s == "up" || t.s == "upward" || t.s == "upwards" || t.s == "upper") {
    return Dir{'w', 0, 0, -1};
  }
  if (t.s == "down" || t.s == "downward" || t.s == "downwards") return Dir{'w', 0, 0, 1};
  if (t.s == "forward" || t.s == "forwards" || t.s == "ahead" || t.s == "front") {
    return Dir{'b', 1, 0, 0};
  }
  if (t.s == "backward" || t.s == "backwards" || t.s == "back" || t.s == "rear") {
    return Dir{'b', -1, 0, 0};
  }
  if (t.s == "right") return Dir{'b', 0, 1, 0};
  if (t.s == "left") return Dir{'b', 0, -1, 0};
  return std::nullopt;
}

// What one action's text said, accumulated over its sentences.
struct Reading {
  bool takeoff = false, land = false, error = false;
  bool moved = false, turned = false;
  double wx = 0, wy = 0, wz = 0;  // World displacement.
  double dyaw = 0;
  std::optional<double> facing;
  bool position = false;
};

class SentenceReader {
 public:
  SentenceReader(const std::vector<Tok>& toks, size_t a, size_t b, double heading)
      : t_(toks), a_(a), b_(b), heading_(heading) {}

  // Adds what the sentence says to `r`; false when it says nothing readable.
  bool Read(Reading* r) {
    bool any = false;
    any |= Takeoff(r);
    any |= Land(r);
    any |= Error(r);
    any |= Diagonal(r) || Moves(r);
    any |= Turn(r);
    any |= Facing(r);
    any |= Position(r);
    return any;
  }

 private:
  bool Has(absl::string_view w) const {
    for (size_t i = a_; i < b_; ++i) {
      if (Is(t_[i], w)) return true;
    }
    return false;
  }

  bool Takeoff(Reading* r) {
    for (size_t i = a_; i < b_; ++i) {
      const bool split = (Is(t_[i], "take") || Is(t_[i], "takes") || Is(t_[i], "took") ||
                          Is(t_[i], "taking")) &&
                         i + 1 < b_ && Is(t_[i + 1], "off");
      if (split || Is(t_[i], "takeoff") || Is(t_[i], "take-off")) {
        r->takeoff = true;
        return true;
      }
    }
    return false;
  }
  bool Land(Reading* r) {
    if (Has("landing") || Has("land") || Has("lands") || Has("landed")) {
      r->land = true;
      return true;
    }
    return false;
  }
  bool Error(Reading* r) {
    for (size_t i = a_; i < b_; ++i) {
      const std::string& w = t_[i].s;
      if (t_[i].type == Tok::kWord &&
          (w == "error" || w == "exception" || w == "traceback" || absl::EndsWith(w, "error"))) {
        r->error = true;
        return true;
      }
    }
    return false;
  }

  void AddBody(Reading* r, double f, double right, double down) {
    const double h = heading_ * M_PI / 180.0;
    r->wx += f * std::cos(h) - right * std::sin(h);
    r->wy += f * std::sin(h) + right * std::cos(h);
    r->wz += down;
    r->moved = true;
  }
  void Add(Reading* r, const Dir& d, double amount, bool body_context) {
    if (d.frame == 'b' || (body_context && d.z == 0 && d.frame == 'b')) {
      AddBody(r, d.x * amount, d.y * amount, d.z * amount);
      return;
    }
    r->wx += d.x * amount;
    r->wy += d.y * amount;
    r->wz += d.z * amount;
    r->moved = true;
  }

  // "fly 5 meters north (and 5 meters east)", "fly up 5 meters", "ascend 5 meters",
  // "move 5 meters in north", "fly 4 meters left in drone's body frame".
  bool Moves(Reading* r) {
    int vertical = 0;
    bool verb = false;
    for (size_t i = a_; i < b_; ++i) {
      if (IsMoveVerb(t_[i])) verb = true;
      if (int v = VerticalVerb(t_[i]); v != 0) {
        verb = true;
        vertical = v;
      }
    }
    if (!verb) return false;
    bool found = false;
    for (size_t i = a_; i < b_; ++i) {
      if (!IsNum(t_[i]) || i + 1 >= b_ || !IsUnit(t_[i + 1])) continue;
      // Skip numbers inside a position bracket.
      const double amount = t_[i].v;
      size_t j = i + 2;
      while (j < b_ && IsFiller(t_[j])) ++j;
      std::optional<Dir> d = j < b_ ? Direction(t_[j]) : std::nullopt;
      if (!d && i > a_) {
        // "fly up 5 meters": the direction right before the number.
        d = Direction(t_[i - 1]);
      }
      if (!d && vertical != 0) d = Dir{'w', 0, 0, static_cast<double>(vertical)};
      if (!d) continue;
      Add(r, *d, amount, Has("body"));
      found = true;
    }
    return found;
  }

  // "Fly the drone in the top-right direction at an angle of 30 degrees from the horizontal
  // axis, in the YZ plane of drone's body frame for a distance of 10 meters."
  bool Diagonal(Reading* r) {
    int vertical = 0, lateral = 0;
    for (size_t i = a_; i < b_; ++i) {
      const std::string& w = t_[i].s;
      if (t_[i].type != Tok::kWord) continue;
      if (absl::StartsWith(w, "top-") || absl::StartsWith(w, "upper-")) vertical = -1;
      if (absl::StartsWith(w, "bottom-") || absl::StartsWith(w, "lower-")) vertical = 1;
      if (vertical != 0 && absl::EndsWith(w, "-right")) lateral = 1;
      if (vertical != 0 && absl::EndsWith(w, "-left")) lateral = -1;
    }
    if (vertical == 0 || lateral == 0) return false;
    std::optional<double> angle, distance;
    for (size_t i = a_; i + 1 < b_; ++i) {
      if (IsNum(t_[i]) && IsDegreeWord(t_[i + 1]) && !angle) angle = t_[i].v;
      if (IsNum(t_[i]) && IsUnit(t_[i + 1])) distance = t_[i].v;
    }
    if (!angle || !distance) return false;
    const double a = *angle * M_PI / 180.0;
    const double along = *distance * std::cos(a) * lateral;
    const double up = *distance * std::sin(a) * vertical;
    if (Has("xz")) {
      AddBody(r, along, 0, up);
    } else if (Has("xy")) {
      AddBody(r, -up, along, 0);
    } else {
      AddBody(r, 0, along, up);
    }
    return true;
  }

  bool Turn(Reading* r) {
    bool verb = false;
    for (size_t i = a_; i < b_; ++i) verb |= IsTurnVerb(t_[i]);
    if (!verb) return false;
    for (size_t i = a_; i + 1 < b_; ++i) {
      if (!IsNum(t_[i]) || !IsDegreeWord(t_[i + 1])) continue;
      // Skip "while facing 45 degrees".
      if (i > a_ && Is(t_[i - 1], "facing")) continue;
      int sign = 0;
      for (size_t j = a_; j < b_; ++j) {
        if (int s = TurnSign(t_[j]); s != 0) {
          sign = s;
          break;
        }
      }
      const double value = t_[i].v;
      const double dyaw = sign == 0 ? value : sign * std::abs(value);
      r->dyaw += dyaw;
      r->turned = true;
      heading_ = Wrap360(heading_ + dyaw);
      return true;
    }
    // "turn to face west"
    for (size_t i = a_; i + 1 < b_; ++i) {
      if (Is(t_[i], "face") || Is(t_[i], "facing")) {
        if (std::optional<double> h = HeadingWord(t_[i + 1].s)) {
          const double dyaw = Wrap180(*h - heading_);
          r->dyaw += dyaw;
          r->turned = true;
          heading_ = *h;
          return true;
        }
      }
    }
    return false;
  }

  bool Facing(Reading* r) {
    for (size_t i = a_; i + 1 < b_; ++i) {
      if (!Is(t_[i], "facing")) continue;
      if (std::optional<double> h = HeadingWord(t_[i + 1].s)) {
        r->facing = *h;
        return true;
      }
      if (IsNum(t_[i + 1])) {
        r->facing = Wrap360(t_[i + 1].v);
        return true;
      }
    }
    return false;
  }

  bool Position(Reading* r) {
    for (size_t i = a_; i + 1 < b_; ++i) {
      if ((Is(t_[i], "to") || Is(t_[i], "at")) && Is(t_[i + 1], "[")) {
        r->position = true;
        return true;
      }
    }
    return false;
  }

  const std::vector<Tok>& t_;
  size_t a_, b_;
  double heading_;
};

struct Segment {
  int number;
  size_t begin, end;  // Token range.
};

// "Action 3:" / "Step 3:" markers; else "3." numbering that counts 1, 2, 3, ...
std::vector<Segment> SemanticSegments(const std::vector<Tok>& t) {
  struct Start {
    int number;
    size_t marker;  // First token of the marker.
    size_t body;    // First token after it.
  };
  std::vector<Start> starts;
  for (size_t i = 0; i + 1 < t.size(); ++i) {
    if ((Is(t[i], "action") || Is(t[i], "step")) && IsInteger(t[i + 1])) {
      size_t body = i + 2;
      if (body < t.size() && (Is(t[body], ":") || Is(t[body], "."))) ++body;
      if (body < t.size() && t[body].type == Tok::kWord) {
        starts.push_back({static_cast<int>(t[i + 1].v), i, body});
      }
    }
  }
  if (starts.empty()) {
    int want = 1;
    for (size_t i = 0; i + 2 < t.size(); ++i) {
      const bool at_start = i == 0 || Is(t[i - 1], ".") || Is(t[i - 1], ":");
      if (at_start && IsInteger(t[i]) && static_cast<int>(t[i].v) == want && Is(t[i + 1], ".") &&
          t[i + 2].type == Tok::kWord) {
        starts.push_back({want, i, i + 2});
        ++want;
      }
    }
  }
  std::vector<Segment> segs;
  for (size_t k = 0; k < starts.size(); ++k) {
    const size_t end = k + 1 < starts.size() ? starts[k + 1].marker : t.size();
    segs.push_back({starts[k].number, starts[k].body, std::max(end, starts[k].body)});
  }
  return segs;
}

std::string SourceText(const std::string& text, const std::vector<Tok>& t, size_t a, size_t b) {
  if (a >= b) return "";
  return std::string(absl::StripAsciiWhitespace(text.substr(t[a].begin, t[b - 1].end - t[a].begin)));
}

ParsedObservation ParseSemantic(const std::string& text, const std::vector<Tok>& t,
                                ObservationFormat format, double heading) {
  ParsedObservation obs;
  obs.format = format;
  for (const Segment& seg : SemanticSegments(t)) {
    Reading r;
    size_t a = seg.begin;
    bool read_any = false;
    size_t last_read_end = a;
    double h = heading;
    while (a < seg.end) {
      size_t b = a;
      while (b < seg.end && !Is(t[b], ".") && !Is(t[b], ";") && !Is(t[b], "!")) ++b;
      SentenceReader reader(t, a, b, h);
      Reading before = r;
      if (reader.Read(&r)) {
        read_any = true;
        last_read_end = b;
        if (r.turned) h = Wrap360(heading + r.dyaw);
      } else if (read_any) {
        r = before;
        break;  // Text after the action (an appended prompt, a remark) is not part of it.
      }
      a = b + 1;
    }
    ParsedAction action;
    action.number = seg.number;
    action.text = SourceText(text, t, seg.begin, read_any ? last_read_end : seg.end);
    action.error = r.error;
    if (r.takeoff) {
      action.kind = ParsedKind::kTakeoff;
      action.transition.set_dz(-2);
    } else if (r.land) {
      action.kind = ParsedKind::kLand;
    } else if (r.moved || r.turned) {
      action.kind = r.moved ? ParsedKind::kMove : ParsedKind::kTurn;
      action.transition.set_dx(r.wx);
      action.transition.set_dy(r.wy);
      action.transition.set_dz(r.wz);
      action.transition.set_dyaw(Wrap180(r.dyaw) == -180 ? 180 : Wrap180(r.dyaw));
    } else if (r.error) {
      action.kind = ParsedKind::kError;
    }
    if (r.turned) heading = Wrap360(heading + r.dyaw);
    if (r.facing) heading = *r.facing;
    if (r.error) {
      obs.has_error = true;
      if (obs.error_text.empty()) obs.error_text = action.text;
    }
    obs.actions.push_back(std::move(action));
  }
  return obs;
}

ParsedObservation ParseNumerical(const std::string& text, const std::vector<Tok>& t) {
  ParsedObservation obs;
  obs.format = ObservationFormat::kNumerical;
  for (size_t i = 0; i + 2 < t.size(); ++i) {
    if (!IsInteger(t[i]) || !Is(t[i + 1], ",")) continue;
    if (i > 0 && !(Is(t[i - 1], ".") || Is(t[i - 1], ":") || Is(t[i - 1], ";"))) continue;
    ParsedAction action;
    action.number = static_cast<int>(t[i].v);
    size_t j = i + 2;
    size_t end = j;
    if (Is(t[j], "[")) {
      std::vector<double> v;
      size_t k = j + 1;
      while (k < t.size() && !Is(t[k], "]")) {
        if (IsNum(t[k])) v.push_back(t[k].v);
        ++k;
      }
      end = std::min(k + 1, t.size());
      if (v.size() == 4) {
        action.transition.set_dx(v[0]);
        action.transition.set_dy(v[1]);
        action.transition.set_dz(v[2]);
        action.transition.set_dyaw(Wrap180(v[3]) == -180 ? 180 : Wrap180(v[3]));
        const bool turn_only = std::abs(v[0]) < 1e-9 && std::abs(v[1]) < 1e-9 &&
                               std::abs(v[2]) < 1e-9 && std::abs(v[3]) > 1e-9;
        action.kind = turn_only ? ParsedKind::kTurn : ParsedKind::kMove;
      }
    } else {
      size_t k = j;
      while (k < t.size() && !Is(t[k], ".")) ++k;
      end = k;
      Reading r;
      SentenceReader reader(t, j, k, 0);
      reader.Read(&r);
      if (r.takeoff) {
        action.kind = ParsedKind::kTakeoff;
        action.transition.set_dz(-2);
      } else if (r.land) {
        action.kind = ParsedKind::kLand;
      } else if (r.error) {
        action.kind = ParsedKind::kError;
      }
      action.error = r.error;
    }
    action.text = SourceText(text, t, i, end);
    if (action.error) {
      obs.has_error = true;
      if (obs.error_text.empty()) obs.error_text = action.text;
    }
    obs.actions.push_back(std::move(action));
    i = end > i ? end - 1 : i;
  }
  return obs;
}

}  // namespace

absl::string_view FormatName(ObservationFormat format) {
  switch (format) {
    case ObservationFormat::kSemanticPublished:
      return "semantic/published";
    case ObservationFormat::kSemanticPaper:
      return "semantic/paper";
    case ObservationFormat::kNumerical:
      return "numerical";
    case ObservationFormat::kUnknown:
      break;
  }
  return "";
}

std::optional<ObservationFormat> FormatFromName(absl::string_view name) {
  if (name == "semantic/published" || name == "semantic") {
    return ObservationFormat::kSemanticPublished;
  }
  if (name == "semantic/paper") return ObservationFormat::kSemanticPaper;
  if (name == "numerical") return ObservationFormat::kNumerical;
  return std::nullopt;
}

ObservationFormat DetectFormat(absl::string_view text) {
  const std::string lower = absl::AsciiStrToLower(text);
  const std::vector<Tok> t = Tokenize(lower);
  for (size_t i = 0; i + 2 < t.size(); ++i) {
    if (IsInteger(t[i]) && Is(t[i + 1], ",") &&
        (Is(t[i + 2], "[") || Is(t[i + 2], "take") || Is(t[i + 2], "takeoff")) &&
        (i == 0 || Is(t[i - 1], ".") || Is(t[i - 1], ":"))) {
      return ObservationFormat::kNumerical;
    }
  }
  if (absl::StrContains(lower, "the uav moves to") ||
      (absl::StrContains(lower, "move ") && absl::StrContains(lower, "in yaw"))) {
    return ObservationFormat::kSemanticPaper;
  }
  for (size_t i = 0; i + 4 < t.size(); ++i) {
    if (Is(t[i], "move") && IsNum(t[i + 1]) && IsUnit(t[i + 2]) && Direction(t[i + 3]) &&
        Is(t[i + 4], "while")) {
      return ObservationFormat::kSemanticPaper;
    }
  }
  if (absl::StrContains(lower, "action")) return ObservationFormat::kSemanticPublished;
  return ObservationFormat::kUnknown;
}

ParsedObservation ParseObservation(absl::string_view text, ObservationFormat hint,
                                   double start_heading) {
  const std::string lower = absl::AsciiStrToLower(text);
  const ObservationFormat format = hint == ObservationFormat::kUnknown ? DetectFormat(text) : hint;
  const std::vector<Tok> t = Tokenize(lower);
  ParsedObservation obs = format == ObservationFormat::kNumerical
                              ? ParseNumerical(lower, t)
                              : ParseSemantic(lower, t, format, start_heading);
  if (obs.format == ObservationFormat::kUnknown) obs.format = ObservationFormat::kSemanticPublished;
  for (const ParsedAction& a : obs.actions) {
    if (a.kind != ParsedKind::kUnreadable) obs.readable = true;
  }
  if (obs.actions.empty()) {
    // No numbered actions: an error report for the whole script is still readable.
    for (const Tok& tok : t) {
      if (tok.type == Tok::kWord && (tok.s == "error" || absl::EndsWith(tok.s, "error"))) {
        obs.has_error = true;
        obs.readable = true;
        obs.error_text = std::string(absl::StripAsciiWhitespace(text));
        break;
      }
    }
  }
  return obs;
}

}  // namespace uavfarm::synthetic
