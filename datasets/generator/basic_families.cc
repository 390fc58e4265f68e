// Basic-style families: one or two actions from the published start (hovering at [0, 0, -10],
// facing north), like the published basic set — vertical pairs, a turn then a body-frame move,
// body-frame diagonals in the YZ plane, and world-frame moves.
//
// Distances are whole metres and every task uses at least one distance the published basic set
// does not (it uses only 4, 5 and 10 m), so no generated ground truth equals a published one.
// Descents are bounded so the vehicle stays at least 3 m above the ground.
#include <cmath>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "base/angles.h"
#include "datasets/generator/families.h"
#include "datasets/generator/plan.h"
#include "datasets/generator/text.h"

namespace uavfarm::datasets::gen {
namespace {

constexpr int kPhrasings = 3;
constexpr double kStartHeightM = 10;
constexpr double kGroundMarginM = 3;

bool PublishedDistance(double d) { return d == 4 || d == 5 || d == 10; }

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

// ---- vertical: up or down, then up or down ----
absl::StatusOr<v1::Task> DrawVertical(Rng& rng) {
  const int v = rng.Below(kPhrasings);
  double first, second;  // Metres down (negative = up).
  for (;;) {
    first = rng.Between(2, 9) * (rng.Coin() ? -1 : 1);
    second = rng.Between(2, 9) * (rng.Coin() ? -1 : 1);
    const double lowest = std::max(first, first + second);  // Deepest point, metres down.
    if (lowest > kStartHeightM - kGroundMarginM) continue;
    if (PublishedDistance(std::abs(first)) && PublishedDistance(std::abs(second))) continue;
    break;
  }
  FlightPlan plan(PublishedStart());
  plan.Move(0, 0, first);
  plan.Move(0, 0, second);
  auto word = [&](double down, int variant) {
    static const char* kUp[] = {"up", "climb", "rise"};
    static const char* kDown[] = {"down", "descend", "drop"};
    return std::string(down < 0 ? kUp[variant] : kDown[variant]);
  };
  const std::string a = Num(std::abs(first)), b = Num(std::abs(second));
  std::string text;
  switch (v) {
    case 0:
      text = absl::StrCat("Fly ", a, " meters ", word(first, 0), ", then fly ", b, " meters ",
                          word(second, 0), ".");
      break;
    case 1:
      text = absl::StrCat(Capitalized(word(first, 1)), " ", a, " m and afterwards ",
                          word(second, 1), " ", b, " m.");
      break;
    default:
      text = absl::StrCat("First ", word(first, 2), " by ", a, " m; next, ", word(second, 2),
                          " by ", b, " m.");
      break;
  }
  v1::Task t = NewTask("vertical", v);
  t.set_text(text);
  SetGroundTruth(plan, &t);
  return t;
}

// A turn at the start of a basic task: by an angle, or to face a compass point (8 of them).
struct BasicTurn {
  bool to_heading = false;
  double dyaw = 0;       // The resulting turn from north, (-180, 180].
  std::string phrase;    // "rotate 60 degrees clockwise", "turn to face south-west".
};

BasicTurn DrawBasicTurn(Rng& rng, int v) {
  BasicTurn t;
  if (rng.Coin()) {
    static const std::vector<double> kAngles = {45, 60, 90, 120, 135, 150, 180};
    const double angle = rng.Pick(kAngles);
    const bool cw = rng.Coin();
    t.dyaw = base::WrapDeg180(cw ? angle : -angle);
    static const char* kVerb[] = {"Turn", "Rotate", "Yaw"};
    t.phrase = angle == 180 ? absl::StrCat(kVerb[v], " 180 degrees")
                            : absl::StrCat(kVerb[v], " ", Num(angle), " degrees ",
                                           cw ? "clockwise" : "counterclockwise");
  } else {
    static const char* kPoints[] = {"north-east", "east", "south-east", "south",
                                    "south-west", "west", "north-west"};
    const int k = rng.Below(7);  // Heading 45 * (k + 1).
    t.to_heading = true;
    t.dyaw = base::WrapDeg180(45.0 * (k + 1));
    static const char* kVerb[] = {"Turn to face", "Rotate until the drone faces",
                                  "Point the nose"};
    t.phrase = absl::StrCat(kVerb[v], " ", v == 2 ? "toward the " : "", kPoints[k]);
  }
  return t;
}

// ---- turn_move: a turn, then one move in the body frame ----
absl::StatusOr<v1::Task> DrawTurnMove(Rng& rng) {
  const int v = rng.Below(kPhrasings);
  BasicTurn turn;
  int body;
  double dist, north, east;
  for (;;) {
    turn = DrawBasicTurn(rng, v);
    body = rng.Below(4);  // Quarter turns clockwise from the nose.
    dist = rng.Between(3, 10);
    const double heading = (turn.dyaw + 90.0 * body) * M_PI / 180.0;
    north = RoundToGrid(dist * std::cos(heading));
    east = RoundToGrid(dist * std::sin(heading));
    // The move must be detected clearly (|dx| or |dy| well over 2 m).
    if (std::max(std::abs(north), std::abs(east)) < 2.5) continue;
    // The published turn-and-move tasks turn 60, 90 or 180 degrees and move 4 or 10 m.
    if (PublishedDistance(dist) &&
        (std::abs(turn.dyaw) == 60 || std::abs(turn.dyaw) == 90 || std::abs(turn.dyaw) == 180)) {
      continue;
    }
    break;
  }
  FlightPlan plan(PublishedStart());
  plan.Turn(turn.dyaw);
  plan.Move(north, east, 0);
  const std::string d = Num(dist), dir = BodyWord(body);
  std::string text;
  switch (v) {
    case 0:
      text = absl::StrCat(turn.phrase, ", then fly ", d, " meters ", dir,
                          " in the drone's body frame.");
      break;
    case 1:
      text = absl::StrCat(turn.phrase, "; next, move ", d, " m ", dir,
                          " relative to the drone's body frame.");
      break;
    default:
      text = absl::StrCat(turn.phrase, ". After the turn, travel ", d, " m ", dir,
                          " in the drone's own (body) frame.");
      break;
  }
  v1::Task t = NewTask("turn_move", v);
  t.set_text(text);
  SetGroundTruth(plan, &t);
  auto& l = *t.mutable_labels();
  l["frame"] = "body";
  l["turn"] = turn.to_heading ? "to-heading" : "by-angle";
  return t;
}

// ---- diagonal: an optional turn, then a straight move in the body YZ plane ----
absl::StatusOr<v1::Task> DrawDiagonal(Rng& rng) {
  const int v = rng.Below(kPhrasings);
  static const std::vector<double> kTurns = {0, 0, 90, -90, 180};
  static const std::vector<double> kAngles = {20, 30, 45, 60};
  double pre, angle, dist, lateral, down;
  bool up, right;
  for (;;) {
    pre = rng.Pick(kTurns);
    angle = rng.Pick(kAngles);
    dist = rng.Between(4, 12);
    up = rng.Coin(), right = rng.Coin();
    lateral = RoundToGrid(dist * std::cos(angle * M_PI / 180.0)) * (right ? 1 : -1);
    down = RoundToGrid(dist * std::sin(angle * M_PI / 180.0)) * (up ? -1 : 1);
    if (std::abs(lateral) < 2.5 && std::abs(down) < 1.5) continue;
    if (down > kStartHeightM - kGroundMarginM) continue;
    if (dist == 10 && angle == 30 && (pre == 0 || pre == 180)) continue;  // The published ones.
    break;
  }
  FlightPlan plan(PublishedStart());
  plan.Turn(pre);
  // Right of the nose at heading psi is [-sin psi, cos psi] in [north, east].
  const double psi = pre * M_PI / 180.0;
  plan.Move(-std::sin(psi) * lateral, std::cos(psi) * lateral, down);
  const std::string where = absl::StrCat(up ? "upper" : "lower", "-", right ? "right" : "left");
  std::string lead;
  if (pre != 0) {
    lead = std::abs(pre) == 180 ? "Turn 180 degrees, then "
                                : absl::StrCat("Rotate 90 degrees ",
                                               pre > 0 ? "clockwise" : "counterclockwise",
                                               ", then ");
  }
  const std::string d = Num(dist), a = Num(angle);
  std::string body;
  switch (v) {
    case 0:
      body = absl::StrCat("fly ", d, " m toward the ", where, " at ", a,
                          " degrees from the horizontal, in the YZ plane of the drone's "
                          "body frame.");
      break;
    case 1:
      body = absl::StrCat("move in a straight line ", d, " meters long to the ", where,
                          ", inclined ", a,
                          " degrees from the horizontal, within the drone's body-frame YZ plane.");
      break;
    default:
      body = absl::StrCat("travel ", d, " m diagonally ", where, " in the YZ plane of the drone's "
                          "body frame, at an angle of ", a, " degrees from the horizontal axis.");
      break;
  }
  v1::Task t = NewTask("diagonal", v);
  t.set_text(lead.empty() ? Capitalized(body) : lead + body);
  SetGroundTruth(plan, &t);
  auto& l = *t.mutable_labels();
  l["frame"] = "body";
  l["direction"] = where;
  return t;
}

// ---- world_move: a compass move or a turn, then a compass or vertical move, world frame ----
absl::StatusOr<v1::Task> DrawWorldMove(Rng& rng) {
  const int v = rng.Below(kPhrasings);
  const bool turn_first = rng.Coin();
  Compass face = Compass::kEast, first_dir = Compass::kNorth, second_dir = Compass::kNorth;
  double first = 0, second = 0;
  bool second_vertical = false;
  for (;;) {
    face = Rotate(Compass::kNorth, rng.Between(1, 3));
    first_dir = static_cast<Compass>(rng.Below(4));
    first = rng.Between(3, 10);
    second_vertical = !turn_first && rng.Coin();
    second_dir = static_cast<Compass>(rng.Below(4));
    if (!turn_first && !second_vertical && second_dir == first_dir) continue;  // Two moves merge.
    second = rng.Between(3, 7) * (second_vertical && rng.Coin() ? 1 : -1);
    if (!second_vertical) second = std::abs(second);
    if (PublishedDistance(first) && (turn_first || PublishedDistance(std::abs(second)))) continue;
    break;
  }
  FlightPlan plan(PublishedStart());
  auto fly = [&](Compass c, double len) {
    double n, e;
    UnitVector(c, &n, &e);
    plan.Move(n * len, e * len, 0);
  };
  std::string text;
  const std::string frame[] = {" in the world frame", " (world frame)", " along world axes"};
  if (turn_first) {
    plan.Face(HeadingDeg(face));
    fly(first_dir, first);
    switch (v) {
      case 0:
        text = absl::StrCat("Turn to face ", CompassWord(face), ", then fly ", Num(first), " m ",
                            CompassWord(first_dir), frame[v], ".");
        break;
      case 1:
        text = absl::StrCat("Point the drone ", CompassWord(face), "; after that move ", Num(first),
                            " meters ", CompassWord(first_dir), frame[v], ", whatever the heading.");
        break;
      default:
        text = absl::StrCat("Rotate until the heading is ", CompassWord(face), ", then travel ",
                            Num(first), " m to the ", CompassWord(first_dir), frame[v], ".");
        break;
    }
  } else {
    fly(first_dir, first);
    std::string then;
    if (second_vertical) {
      plan.Move(0, 0, second);
      then = absl::StrCat(second < 0 ? "climb " : "descend ", Num(std::abs(second)), " m");
    } else {
      fly(second_dir, second);
      then = absl::StrCat(Num(second), " m ", CompassWord(second_dir));
    }
    switch (v) {
      case 0:
        text = absl::StrCat("Fly ", Num(first), " m ", CompassWord(first_dir), frame[v],
                            ", then ", then, ".");
        break;
      case 1:
        text = absl::StrCat("Move ", Num(first), " meters ", CompassWord(first_dir), frame[v],
                            "; next, ", then, ".");
        break;
      default:
        text = absl::StrCat("Without turning, go ", Num(first), " m ", CompassWord(first_dir),
                            frame[v], " and after that ", then, ".");
        break;
    }
  }
  v1::Task t = NewTask("world_move", v);
  t.set_text(text);
  SetGroundTruth(plan, &t);
  (*t.mutable_labels())["frame"] = "world";
  (*t.mutable_labels())["turn"] = turn_first ? "to-heading" : "none";
  return t;
}

}  // namespace

std::vector<Family> BasicFamilies() {
  const Style b = Style::kBasic;
  return {
      {"vertical", b, "two vertical moves (up or down each), staying clear of the ground",
       kPhrasings, DrawVertical},
      {"turn_move", b,
       "a turn (by 45-180 degrees either way, or to one of seven compass points), then one "
       "body-frame move",
       kPhrasings, DrawTurnMove},
      {"diagonal", b,
       "an optional turn, then a straight body-frame move in the YZ plane at 20-60 degrees",
       kPhrasings, DrawDiagonal},
      {"world_move", b,
       "a world-frame compass move after a turn (the heading must not matter), or two moves",
       kPhrasings, DrawWorldMove},
  };
}

}  // namespace uavfarm::datasets::gen
