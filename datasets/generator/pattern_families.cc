// Advanced-style families: take-off and climb, then square and rectangle patterns with
// orientation rules, repeats, shifts, height changes, reversal, mirroring and figure-8s.
//
// Every family renders its description with one phrasing index v in [0, 3) used for each
// clause, so the three phrasings are whole, consistent texts. All lengths are whole metres from
// 3 to 10 (always above the 2 m detection threshold), and a task never uses the published
// tasks' 5 m climb with 5 m sides, so no generated ground truth equals a published one.
#include <string>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "base/angles.h"
#include "datasets/generator/families.h"
#include "datasets/generator/plan.h"
#include "datasets/generator/text.h"

namespace uavfarm::datasets::gen {
namespace {

constexpr int kPhrasings = 3;

enum class Words { kCompass, kWorldRelative };

struct Shape {
  Compass first = Compass::kNorth;
  bool clockwise = true;
  double a = 5, b = 5;  // Lengths of the legs along `first` and across it.
  bool square() const { return a == b; }
  std::vector<Leg> legs() const { return Rectangle(first, clockwise, a, b); }
  std::string noun() const { return square() ? "square" : "rectangle"; }
};

Shape DrawShape(Rng& rng, bool allow_rectangle) {
  Shape s;
  s.first = static_cast<Compass>(rng.Below(4));
  s.clockwise = rng.Coin();
  s.a = rng.Between(3, 10);
  s.b = s.a;
  if (allow_rectangle && rng.Below(3) == 0) {
    while (s.b == s.a) s.b = rng.Between(3, 10);
  }
  return s;
}

struct NovelStart {
  double climb;
  Shape shape;
};

// A climb and a shape, drawn again until they differ from the published tasks, which all
// climb 5 m and fly 5 m sides.
NovelStart DrawNovelStart(Rng& rng, bool allow_rectangle) {
  NovelStart o;
  do {
    o.climb = rng.Between(3, 10);
    o.shape = DrawShape(rng, allow_rectangle);
  } while (o.climb == 5 && o.shape.a == 5 && o.shape.b == 5);
  return o;
}

std::string LegWord(const Leg& leg, Words w) {
  const Compass c = CompassOfLeg(leg);
  return w == Words::kCompass ? CompassWord(c) : WorldRelativeWord(c);
}

std::string Opening(double climb, int v) {
  switch (v) {
    case 0: return absl::StrCat("Take off and climb ", Num(climb), " m.");
    case 1: return absl::StrCat("After take-off, rise ", Num(climb), " meters.");
    default: return absl::StrCat("Lift off, then gain ", Num(climb), " meters of height.");
  }
}

std::string DescribeShape(const Shape& s, Words w, int v) {
  const std::string frame = w == Words::kCompass ? "" : " in the world frame";
  std::vector<std::string> dirs, parts;
  for (const Leg& leg : s.legs()) {
    dirs.push_back(LegWord(leg, w));
    parts.push_back(absl::StrCat(Num(leg.north != 0 ? std::abs(leg.north) : std::abs(leg.east)),
                                 " m ", LegWord(leg, w)));
  }
  if (s.square()) {
    switch (v) {
      case 0: return absl::StrCat("Fly a ", Num(s.a), " m square, moving ", JoinList(dirs), frame, ".");
      case 1:
        return absl::StrCat("Trace a square with ", Num(s.a), "-meter sides, its legs heading ",
                            JoinList(dirs), frame, ".");
      default:
        return absl::StrCat("Follow a square path of side ", Num(s.a), " m in the order ",
                            JoinList(dirs), frame, ".");
    }
  }
  switch (v) {
    case 0:
      return absl::StrCat("Fly a ", Num(s.a), " m by ", Num(s.b), " m rectangle: ",
                          JoinList(parts), frame, ".");
    case 1: return absl::StrCat("Trace a rectangle whose legs are ", JoinList(parts), frame, ".");
    default: return absl::StrCat("Follow a rectangular path of ", JoinList(parts), frame, ".");
  }
}

// The orientation rule as a verb phrase (no leading capital, no full stop).
std::string OrientationPhrase(Orientation o, const std::string& noun, int v) {
  switch (o) {
    case Orientation::kAlong: {
      static const char* k[] = {"face the direction of travel on every leg",
                                "keep the nose pointed the way the drone is moving",
                                "turn before each leg so the drone looks where it is going"};
      return k[v];
    }
    case Orientation::kOpposite: {
      static const char* k[] = {"face away from the direction of travel on every leg",
                                "keep the tail pointed the way the drone is moving",
                                "turn before each leg so the drone flies it backwards, facing "
                                "opposite to its motion"};
      return k[v];
    }
    case Orientation::kInward:
      switch (v) {
        case 0:
          return absl::StrCat("face the inside of the ", noun,
                              " on every side, perpendicular to the leg being flown");
        case 1:
          return absl::StrCat("turn before each side so the drone looks across the interior of the ",
                              noun, ", at right angles to its path");
        default:
          return absl::StrCat("keep the camera on the enclosed area: on each side, face "
                              "perpendicular to the motion, toward the middle of the ",
                              noun);
      }
    case Orientation::kKeep: {
      static const char* k[] = {"do not turn, keeping the current heading",
                                "keep the heading you have, without turning",
                                "fly without any turns"};
      return k[v];
    }
  }
  return "";
}

std::string OrientationName(Orientation o) {
  switch (o) {
    case Orientation::kAlong: return "along";
    case Orientation::kOpposite: return "opposite";
    case Orientation::kInward: return "inward";
    case Orientation::kKeep: return "keep";
  }
  return "";
}

std::string SingleOrientation(Orientation o, const std::string& noun, int v) {
  static const char* kLead[] = {"While flying it, ", "Throughout the ", "On this pattern, "};
  std::string lead = kLead[v];
  if (v == 1) lead = absl::StrCat(lead, noun, ", ");
  return absl::StrCat(lead, OrientationPhrase(o, noun, v), ".");
}

// Orientation of a two-pattern task: one sentence for both when they share the rule.
std::string PairOrientation(Orientation first, Orientation second, const std::string& noun,
                            const std::string& nouns, int v) {
  if (first == second) {
    static const char* kLead[] = {"On both ", "For each of the two ", "In both "};
    return absl::StrCat(kLead[v], nouns, ", ", OrientationPhrase(first, noun, v), ".");
  }
  return absl::StrCat("On the first ", noun, ", ", OrientationPhrase(first, noun, v),
                      "; on the second ", noun, ", ", OrientationPhrase(second, noun, v), ".");
}

v1::Task NewTask(const std::string& family, int v) {
  v1::Task t;
  *t.mutable_start() = PublishedStart();
  t.set_start_airborne(true);
  t.set_family(family);
  (*t.mutable_labels())["phrasing"] = absl::StrCat(v);
  return t;
}

void SetGroundTruth(const FlightPlan& plan, v1::Task* t) {
  for (const v1::Action& a : plan.actions()) *t->add_ground_truth() = a;
}

void LabelShape(const Shape& s, Words w, v1::Task* t) {
  auto& l = *t->mutable_labels();
  l["shape"] = s.noun();
  l["directions"] = w == Words::kCompass ? "compass" : "world-relative";
}

// A start heading set by turning: to a compass heading or by an angle.
struct HeadingStep {
  bool by_angle = false;
  double dyaw = 0;      // When by_angle: the turn, clockwise positive.
  Compass face = Compass::kNorth;  // Otherwise: the heading to face.
};

std::string StepPhrase(const HeadingStep& s) {
  if (!s.by_angle) return absl::StrCat("turn to face ", CompassWord(s.face));
  if (std::abs(s.dyaw) == 180) return "turn around by 180 degrees";
  return absl::StrCat("rotate ", Num(std::abs(s.dyaw)), " degrees ",
                      s.dyaw > 0 ? "clockwise" : "counterclockwise");
}

// Draws a step that changes the heading `from` (degrees); returns the new heading.
HeadingStep DrawStep(Rng& rng, double from, double* to) {
  HeadingStep s;
  if (rng.Below(3) == 0) {
    s.by_angle = true;
    static const std::vector<double> kTurns = {90, -90, 180};
    s.dyaw = rng.Pick(kTurns);
    *to = base::WrapDeg360(from + s.dyaw);
  } else {
    do {
      s.face = static_cast<Compass>(rng.Below(4));
    } while (HeadingDeg(s.face) == from);
    *to = HeadingDeg(s.face);
  }
  return s;
}

void FlyStep(const HeadingStep& s, FlightPlan* plan) {
  if (s.by_angle) {
    plan->Turn(s.dyaw);
  } else {
    plan->Face(HeadingDeg(s.face));
  }
}

Compass CompassOfHeading(double deg) { return static_cast<Compass>(static_cast<int>(deg / 90) % 4); }

// ---- scan: one square or rectangle, world frame, keep / along / opposite heading ----
absl::StatusOr<v1::Task> DrawScan(Rng& rng) {
  const int v = rng.Below(kPhrasings);
  const auto [climb, s] = DrawNovelStart(rng, true);
  const Words w = rng.Coin() ? Words::kCompass : Words::kWorldRelative;
  static const std::vector<Orientation> kModes = {Orientation::kKeep, Orientation::kAlong,
                                                  Orientation::kOpposite};
  const Orientation o = rng.Pick(kModes);
  FlightPlan plan(PublishedStart());
  plan.TakeOffAndClimb(climb);
  if (absl::Status st = plan.FlyPattern(s.legs(), o); !st.ok()) return st;
  v1::Task t = NewTask("scan", v);
  t.set_text(absl::StrCat(Opening(climb, v), " ", DescribeShape(s, w, v), " ",
                          SingleOrientation(o, s.noun(), v)));
  SetGroundTruth(plan, &t);
  LabelShape(s, w, &t);
  (*t.mutable_labels())["orientation"] = OrientationName(o);
  (*t.mutable_labels())["structure"] = "single";
  return t;
}

// ---- examine: one pattern flown facing its interior on every side ----
absl::StatusOr<v1::Task> DrawExamine(Rng& rng) {
  const int v = rng.Below(kPhrasings);
  const auto [climb, s] = DrawNovelStart(rng, true);
  const Words w = rng.Coin() ? Words::kCompass : Words::kWorldRelative;
  FlightPlan plan(PublishedStart());
  plan.TakeOffAndClimb(climb);
  if (absl::Status st = plan.FlyPattern(s.legs(), Orientation::kInward); !st.ok()) return st;
  static const char* kPurpose[] = {"You are surveying the ground enclosed by the pattern.",
                                   "The goal is to inspect the area inside the pattern.",
                                   "This flight examines an enclosed area."};
  v1::Task t = NewTask("examine", v);
  t.set_text(absl::StrCat(Opening(climb, v), " ", kPurpose[v], " ", DescribeShape(s, w, v), " ",
                          SingleOrientation(Orientation::kInward, s.noun(), v)));
  SetGroundTruth(plan, &t);
  LabelShape(s, w, &t);
  (*t.mutable_labels())["orientation"] = "inward";
  (*t.mutable_labels())["structure"] = "single";
  return t;
}

// ---- heading_scan: a start heading set by one or two turns, then held for the pattern ----
absl::StatusOr<v1::Task> DrawHeadingScan(Rng& rng) {
  const int v = rng.Below(kPhrasings);
  const auto [climb, s] = DrawNovelStart(rng, true);
  const Words w = rng.Coin() ? Words::kCompass : Words::kWorldRelative;
  std::vector<HeadingStep> steps;
  double heading = 0;
  const int n = rng.Between(1, 2);
  for (int i = 0; i < n; ++i) steps.push_back(DrawStep(rng, heading, &heading));
  FlightPlan plan(PublishedStart());
  plan.TakeOffAndClimb(climb);
  for (const HeadingStep& st : steps) FlyStep(st, &plan);
  if (absl::Status st = plan.FlyPattern(s.legs(), Orientation::kKeep); !st.ok()) return st;
  std::string turns = StepPhrase(steps[0]);
  if (steps.size() > 1) absl::StrAppend(&turns, ", and after that ", StepPhrase(steps[1]));
  const std::string final_word = CompassWord(CompassOfHeading(heading));
  std::string hold;
  switch (v) {
    case 0: hold = absl::StrCat("Keep facing ", final_word, " for the whole ", s.noun(), "."); break;
    case 1: hold = absl::StrCat("Hold that heading (", final_word, ") without turning while you fly the ", s.noun(), "."); break;
    default: hold = absl::StrCat("The drone must stay facing ", final_word, " on every leg of the ", s.noun(), "."); break;
  }
  v1::Task t = NewTask("heading_scan", v);
  t.set_text(absl::StrCat(Opening(climb, v), " Then ", turns, ". ", DescribeShape(s, w, v), " ",
                          hold));
  SetGroundTruth(plan, &t);
  LabelShape(s, w, &t);
  (*t.mutable_labels())["orientation"] = "fixed";
  (*t.mutable_labels())["start_heading"] = final_word;
  (*t.mutable_labels())["structure"] = "single";
  return t;
}

// ---- body_scan: the pattern in the drone's body frame, fixed heading or turning at corners ----
absl::StatusOr<v1::Task> DrawBodyScan(Rng& rng) {
  const int v = rng.Below(kPhrasings);
  const bool corners = rng.Coin();
  auto [climb, s] = DrawNovelStart(rng, !corners);
  if (corners) s.first = Compass::kNorth;  // The first side is flown straight ahead.
  // An optional start heading; the body frame turns with it.
  double heading = 0;
  std::vector<HeadingStep> steps;
  if (rng.Below(3) != 0) steps.push_back(DrawStep(rng, heading, &heading));
  const int nose = static_cast<int>(heading / 90);
  FlightPlan plan(PublishedStart());
  plan.TakeOffAndClimb(climb);
  for (const HeadingStep& st : steps) FlyStep(st, &plan);
  std::string lead = steps.empty() ? "" : absl::StrCat(" Then ", StepPhrase(steps[0]), ".");
  std::string body;
  if (corners) {
    const double turn = s.clockwise ? 90 : -90;
    for (int i = 0; i < 4; ++i) {
      double n, e;
      UnitVector(CompassOfHeading(plan.state().yaw()), &n, &e);
      plan.Move(n * s.a, e * s.a, 0);
      if (i < 3) plan.Turn(turn);
    }
    const std::string side = s.clockwise ? "right" : "left";
    switch (v) {
      case 0:
        body = absl::StrCat("Fly a ", Num(s.a), " m square using only forward moves in the "
                            "drone's body frame, turning 90 degrees ", side,
                            " between one side and the next.");
        break;
      case 1:
        body = absl::StrCat("In the drone's body frame, fly ", Num(s.a), " m forward four times "
                            "to close a square, with a 90-degree ", side,
                            " turn after each of the first three sides.");
        break;
      default:
        body = absl::StrCat("Close a square with ", Num(s.a), " m sides by moving forward in the "
                            "drone's body frame and turning ", side,
                            " 90 degrees at each corner in between (not after the last side).");
        break;
    }
  } else {
    std::vector<std::string> parts;
    int dir = static_cast<int>(s.first);
    for (int i = 0; i < 4; ++i) {
      const double len = i % 2 == 0 ? s.a : s.b;
      parts.push_back(absl::StrCat(Num(len), " m ", BodyWord(dir)));
      double n, e;
      UnitVector(Rotate(Compass::kNorth, nose + dir), &n, &e);
      plan.Move(n * len, e * len, 0);
      dir = (dir + (s.clockwise ? 1 : 3)) % 4;
    }
    switch (v) {
      case 0:
        body = absl::StrCat("Without turning", steps.empty() ? "" : " again",
                            ", fly a ", s.noun(), " in the drone's body frame: ", JoinList(parts), ".");
        break;
      case 1:
        body = absl::StrCat("Keeping the heading fixed, move in the drone's body frame ",
                            JoinList(parts), ".");
        break;
      default:
        body = absl::StrCat("Relative to the drone's body frame and with no further turns, fly ",
                            JoinList(parts), ".");
        break;
    }
  }
  v1::Task t = NewTask("body_scan", v);
  t.set_text(absl::StrCat(Opening(climb, v), lead, " ", body));
  SetGroundTruth(plan, &t);
  auto& l = *t.mutable_labels();
  l["shape"] = s.noun();
  l["frame"] = "body";
  l["body_mode"] = corners ? "corners" : "fixed";
  l["orientation"] = corners ? "along" : "fixed";
  l["start_heading"] = CompassWord(CompassOfHeading(heading));
  l["structure"] = "single";
  return t;
}

// Orientation pairs for the two patterns of the composed families.
const std::vector<std::pair<Orientation, Orientation>>& ComposedPairs() {
  using O = Orientation;
  static const auto* k = new std::vector<std::pair<O, O>>{
      {O::kKeep, O::kKeep},       {O::kKeep, O::kInward},  {O::kInward, O::kInward},
      {O::kAlong, O::kAlong},     {O::kKeep, O::kAlong},   {O::kOpposite, O::kOpposite},
      {O::kInward, O::kKeep}};
  return *k;
}

// ---- repeat: the same pattern flown twice in place ----
absl::StatusOr<v1::Task> DrawRepeat(Rng& rng) {
  const int v = rng.Below(kPhrasings);
  const auto [climb, s] = DrawNovelStart(rng, true);
  const Words w = rng.Coin() ? Words::kCompass : Words::kWorldRelative;
  static const std::vector<Orientation> kModes = {Orientation::kKeep, Orientation::kAlong,
                                                  Orientation::kOpposite, Orientation::kInward};
  const Orientation o = rng.Pick(kModes);
  FlightPlan plan(PublishedStart());
  plan.TakeOffAndClimb(climb);
  for (int pass = 0; pass < 2; ++pass) {
    if (absl::Status st = plan.FlyPattern(s.legs(), o); !st.ok()) return st;
  }
  const std::string again[] = {
      absl::StrCat("Then fly the same ", s.noun(), " a second time."),
      absl::StrCat("When it is closed, fly the identical ", s.noun(), " once more from the same start."),
      absl::StrCat("Repeat the whole ", s.noun(), " once.")};
  v1::Task t = NewTask("repeat", v);
  t.set_text(absl::StrCat(Opening(climb, v), " ", DescribeShape(s, w, v), " ", again[v], " ",
                          PairOrientation(o, o, s.noun(), "passes", v)));
  SetGroundTruth(plan, &t);
  LabelShape(s, w, &t);
  (*t.mutable_labels())["orientation"] = OrientationName(o);
  (*t.mutable_labels())["structure"] = "repeat";
  return t;
}

// The optional height change between two patterns: 0, or a climb (< 0) / descent (> 0) in
// metres down.
std::string HeightPhrase(double down, int v) {
  const std::string d = Num(std::abs(down));
  if (down < 0) {
    static const char* k[] = {"climb ", "ascend a further ", "rise another "};
    return absl::StrCat(k[v], d, " m");
  }
  static const char* k[] = {"descend ", "drop ", "go down "};
  return absl::StrCat(k[v], d, " m");
}

double DrawHeightChange(Rng& rng) {
  const double d = rng.Between(3, 8);
  return rng.Coin() ? -d : d;
}

// ---- shift_repeat: pattern, a sideways shift without turning, the same pattern again ----
absl::StatusOr<v1::Task> DrawShiftRepeat(Rng& rng) {
  const int v = rng.Below(kPhrasings);
  const auto [climb, s] = DrawNovelStart(rng, true);
  const Words w = rng.Coin() ? Words::kCompass : Words::kWorldRelative;
  const auto [o1, o2] = rng.Pick(ComposedPairs());
  const Compass shift_dir = static_cast<Compass>(rng.Below(4));
  const double shift = rng.Between(3, 10);
  FlightPlan plan(PublishedStart());
  plan.TakeOffAndClimb(climb);
  if (absl::Status st = plan.FlyPattern(s.legs(), o1); !st.ok()) return st;
  double n, e;
  UnitVector(shift_dir, &n, &e);
  plan.Move(n * shift, e * shift, 0);
  if (absl::Status st = plan.FlyPattern(s.legs(), o2); !st.ok()) return st;
  const std::string sd = CompassWord(shift_dir), sl = Num(shift);
  const std::string move[] = {
      absl::StrCat("Next, move ", sl, " m ", sd, " without turning and fly the same ", s.noun(),
                   " again from there."),
      absl::StrCat("Then shift ", sl, " meters to the ", sd,
                   ", keeping your heading, and repeat the ", s.noun(), "."),
      absl::StrCat("Afterwards slide ", sl, " m ", sd,
                   " (no turn) and fly an identical ", s.noun(), " from the new spot.")};
  v1::Task t = NewTask("shift_repeat", v);
  t.set_text(absl::StrCat(Opening(climb, v), " ", DescribeShape(s, w, v), " ", move[v], " ",
                          PairOrientation(o1, o2, s.noun(), s.noun() + "s", v)));
  SetGroundTruth(plan, &t);
  LabelShape(s, w, &t);
  auto& l = *t.mutable_labels();
  l["orientation"] = OrientationName(o1) + "/" + OrientationName(o2);
  l["structure"] = "transformed";
  return t;
}

// ---- climb_repeat: pattern, climb or descend, the same pattern again ----
absl::StatusOr<v1::Task> DrawClimbRepeat(Rng& rng) {
  const int v = rng.Below(kPhrasings);
  const auto [climb, s] = DrawNovelStart(rng, true);
  const Words w = rng.Coin() ? Words::kCompass : Words::kWorldRelative;
  const auto [o1, o2] = rng.Pick(ComposedPairs());
  const double down = DrawHeightChange(rng);
  FlightPlan plan(PublishedStart());
  plan.TakeOffAndClimb(climb);
  if (absl::Status st = plan.FlyPattern(s.legs(), o1); !st.ok()) return st;
  plan.Move(0, 0, down);
  if (absl::Status st = plan.FlyPattern(s.legs(), o2); !st.ok()) return st;
  const std::string h = HeightPhrase(down, v);
  const std::string again[] = {
      absl::StrCat("Then ", h, " and fly the same ", s.noun(), " again at the new height."),
      absl::StrCat("Once it is closed, ", h, " and repeat the ", s.noun(), " there."),
      absl::StrCat("Next ", h, ", then fly an identical ", s.noun(), " directly above or below the first.")};
  v1::Task t = NewTask("climb_repeat", v);
  t.set_text(absl::StrCat(Opening(climb, v), " ", DescribeShape(s, w, v), " ", again[v], " ",
                          PairOrientation(o1, o2, s.noun(), s.noun() + "s", v)));
  SetGroundTruth(plan, &t);
  LabelShape(s, w, &t);
  auto& l = *t.mutable_labels();
  l["orientation"] = OrientationName(o1) + "/" + OrientationName(o2);
  l["structure"] = "transformed";
  return t;
}

// Orientation rules for the reverse and mirror families (the same on both patterns).
const std::vector<Orientation>& SecondPatternModes() {
  static const auto* k = new std::vector<Orientation>{Orientation::kKeep, Orientation::kAlong,
                                                      Orientation::kInward, Orientation::kInward};
  return *k;
}

// ---- reverse: pattern, optional height change, the pattern flown backwards ----
absl::StatusOr<v1::Task> DrawReverse(Rng& rng) {
  const int v = rng.Below(kPhrasings);
  const auto [climb, s] = DrawNovelStart(rng, true);
  const Words w = rng.Coin() ? Words::kCompass : Words::kWorldRelative;
  const Orientation o = rng.Pick(SecondPatternModes());
  const double down = rng.Coin() ? DrawHeightChange(rng) : 0;
  FlightPlan plan(PublishedStart());
  plan.TakeOffAndClimb(climb);
  if (absl::Status st = plan.FlyPattern(s.legs(), o); !st.ok()) return st;
  plan.Move(0, 0, down);
  if (absl::Status st = plan.FlyPattern(Reversed(s.legs()), o); !st.ok()) return st;
  const std::string h = down == 0 ? "" : absl::StrCat(HeightPhrase(down, v), ", then ");
  const std::string back[] = {
      absl::StrCat("Then ", h, "fly the same ", s.noun(),
                   " in reverse, retracing it from its end back to its start: the legs in reverse "
                   "order, each flown the opposite way."),
      absl::StrCat("After that, ", h, "retrace the ", s.noun(),
                   " backwards, so every leg is flown in the opposite direction and in reverse "
                   "order."),
      absl::StrCat("Next, ", h, "fly it in reverse order, starting with the last leg reversed "
                   "and finishing with the first leg reversed.")};
  v1::Task t = NewTask("reverse", v);
  t.set_text(absl::StrCat(Opening(climb, v), " ", DescribeShape(s, w, v), " ", back[v], " ",
                          PairOrientation(o, o, s.noun(), "passes", v)));
  SetGroundTruth(plan, &t);
  LabelShape(s, w, &t);
  auto& l = *t.mutable_labels();
  l["orientation"] = OrientationName(o);
  l["height_change"] = Num(down == 0 ? 0.0 : -down);
  l["structure"] = "transformed";
  return t;
}

// ---- mirror: pattern, optional height change, its mirror image across the X axis ----
absl::StatusOr<v1::Task> DrawMirror(Rng& rng) {
  const int v = rng.Below(kPhrasings);
  const auto [climb, s] = DrawNovelStart(rng, true);
  const Words w = rng.Coin() ? Words::kCompass : Words::kWorldRelative;
  const Orientation o = rng.Pick(SecondPatternModes());
  const double down = rng.Coin() ? DrawHeightChange(rng) : 0;
  FlightPlan plan(PublishedStart());
  plan.TakeOffAndClimb(climb);
  if (absl::Status st = plan.FlyPattern(s.legs(), o); !st.ok()) return st;
  plan.Move(0, 0, down);
  if (absl::Status st = plan.FlyPattern(MirroredAcrossX(s.legs()), o); !st.ok()) return st;
  const std::string h =
      down == 0 ? "" : absl::StrCat(Capitalized(HeightPhrase(down, v)), ". ");
  const std::string second[] = {
      absl::StrCat(h, "Next, fly a second ", s.noun(),
                   " that mirrors the first across the north-south (X) axis."),
      absl::StrCat(h, "Then fly the mirror image of the first ", s.noun(),
                   " with respect to the X axis, the north-south line through the start."),
      absl::StrCat(h, "Follow it with a second ", s.noun(),
                   ", symmetric to the first about the north-south X axis.")};
  v1::Task t = NewTask("mirror", v);
  t.set_text(absl::StrCat(Opening(climb, v), " ", DescribeShape(s, w, v), " ", second[v], " ",
                          PairOrientation(o, o, s.noun(), s.noun() + "s", v)));
  SetGroundTruth(plan, &t);
  LabelShape(s, w, &t);
  auto& l = *t.mutable_labels();
  l["orientation"] = OrientationName(o);
  l["height_change"] = Num(down == 0 ? 0.0 : -down);
  l["structure"] = "transformed";
  return t;
}

// ---- figure8: two squares meeting at the start, in diagonally opposite quadrants ----
struct Lobe {
  Compass fore_aft;  // kNorth (front) or kSouth (rear).
  Compass lateral;   // kEast (right) or kWest (left).
  bool starts_fore_aft;
  std::vector<Leg> legs(double side) const {
    const Compass a = starts_fore_aft ? fore_aft : lateral;
    const Compass b = starts_fore_aft ? lateral : fore_aft;
    std::vector<Leg> out;
    for (Compass c : {a, b, Rotate(a, 2), Rotate(b, 2)}) {
      double n, e;
      UnitVector(c, &n, &e);
      out.push_back({RoundToGrid(n * side), RoundToGrid(e * side)});
    }
    return out;
  }
  Compass first() const { return starts_fore_aft ? fore_aft : lateral; }
};

std::string PlacementWords(const Lobe& l, int v) {
  const std::string rel = absl::StrCat(l.fore_aft == Compass::kNorth ? "front" : "rear", "-",
                                       l.lateral == Compass::kEast ? "right" : "left");
  const std::string compass = absl::StrCat(CompassWord(l.fore_aft), "-", CompassWord(l.lateral));
  switch (v) {
    case 0: return rel;
    case 1: return compass;
    default: return absl::StrCat(rel, " (", compass, ")");
  }
}

absl::StatusOr<v1::Task> DrawFigureEight(Rng& rng) {
  const int v = rng.Below(kPhrasings);
  double climb, side;
  do {
    climb = rng.Between(3, 10);
    side = rng.Between(3, 10);
  } while (climb == 5 && side == 5);
  Lobe first;
  first.fore_aft = rng.Coin() ? Compass::kNorth : Compass::kSouth;
  first.lateral = rng.Coin() ? Compass::kEast : Compass::kWest;
  first.starts_fore_aft = rng.Coin();
  Lobe second{Rotate(first.fore_aft, 2), Rotate(first.lateral, 2), rng.Coin()};
  using O = Orientation;
  static const std::vector<std::pair<O, O>> kPairs = {
      {O::kAlong, O::kAlong},    {O::kAlong, O::kInward}, {O::kInward, O::kAlong},
      {O::kInward, O::kInward},  {O::kOpposite, O::kAlong}, {O::kAlong, O::kOpposite},
      {O::kKeep, O::kInward},    {O::kInward, O::kKeep}};
  const auto [o1, o2] = rng.Pick(kPairs);
  FlightPlan plan(PublishedStart());
  plan.TakeOffAndClimb(climb);
  if (absl::Status st = plan.FlyPattern(first.legs(side), o1); !st.ok()) return st;
  if (absl::Status st = plan.FlyPattern(second.legs(side), o2); !st.ok()) return st;
  // v = 0 names directions relative to the take-off heading (north); the others use compass words.
  auto dir = [&](Compass c) { return v == 0 ? WorldRelativeWord(c) : CompassWord(c); };
  std::string text = Opening(climb, v);
  switch (v) {
    case 0:
      absl::StrAppend(&text, " Fly a figure 8 made of two ", Num(side),
                      " m squares that touch at your current position; directions are relative "
                      "to your heading at take-off. The first square lies to your ",
                      PlacementWords(first, v), " and starts by moving ", dir(first.first()),
                      "; the second lies to your ", PlacementWords(second, v),
                      " and starts by moving ", dir(second.first()), ".");
      break;
    case 1:
      absl::StrAppend(&text, " Draw a figure of eight from two squares with ", Num(side),
                      "-meter sides joined at the start point. Fly the ",
                      PlacementWords(first, v), " square first, beginning with its ",
                      dir(first.first()), " leg, then the ", PlacementWords(second, v),
                      " square, beginning with its ", dir(second.first()), " leg.");
      break;
    default:
      absl::StrAppend(&text, " Trace a horizontal figure 8 whose two loops are ", Num(side),
                      " m squares sharing one corner at the start. Begin with the square on your ",
                      PlacementWords(first, v), ", heading ", dir(first.first()),
                      " first, and finish with the one on your ", PlacementWords(second, v),
                      ", heading ", dir(second.first()), " first.");
      break;
  }
  absl::StrAppend(&text, " ", PairOrientation(o1, o2, "square", "squares", v));
  v1::Task t = NewTask("figure8", v);
  t.set_text(text);
  SetGroundTruth(plan, &t);
  auto& l = *t.mutable_labels();
  l["shape"] = "square";
  l["placement"] = absl::StrCat(PlacementWords(first, 0), "/", PlacementWords(second, 0));
  l["orientation"] = OrientationName(o1) + "/" + OrientationName(o2);
  l["structure"] = "figure8";
  return t;
}

}  // namespace

std::vector<Family> PatternFamilies() {
  const Style a = Style::kAdvanced;
  return {
      {"scan", a, "one square or rectangle in world directions; keep, along or opposite heading",
       kPhrasings, DrawScan},
      {"body_scan", a,
       "a square or rectangle in the body frame: fixed heading, or forward moves turning at "
       "the corners; optional start heading",
       kPhrasings, DrawBodyScan},
      {"heading_scan", a, "a start heading set by one or two turns, held for a world-frame pattern",
       kPhrasings, DrawHeadingScan},
      {"examine", a, "one pattern flown facing its interior, perpendicular to each side",
       kPhrasings, DrawExamine},
      {"repeat", a, "the same pattern twice in place, with one orientation rule", kPhrasings,
       DrawRepeat},
      {"shift_repeat", a, "pattern, a shift without turning, the same pattern again", kPhrasings,
       DrawShiftRepeat},
      {"climb_repeat", a, "pattern, a climb or descent, the same pattern again", kPhrasings,
       DrawClimbRepeat},
      {"reverse", a,
       "pattern, optional height change, then the pattern reversed (legs in reverse order, each "
       "mirrored)",
       kPhrasings, DrawReverse},
      {"mirror", a,
       "pattern, optional height change, then its mirror image across the north-south X axis",
       kPhrasings, DrawMirror},
      {"figure8", a,
       "two squares meeting at the start in diagonal quadrants (four placements), an orientation "
       "rule per square",
       kPhrasings, DrawFigureEight},
  };
}

}  // namespace uavfarm::datasets::gen
