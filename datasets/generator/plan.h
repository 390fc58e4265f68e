// Flight plans: the ground truth of a procedural task, built the way the published tasks are.
//
// A FlightPlan starts from a vehicle state and appends one transition per skill call: a world
// move [dx, dy, dz], or a turn. Turning to a heading takes the shorter way (a half turn is
// +180, as the published ground truth writes it) and a turn of 0 emits nothing, so a plan never
// holds an undetectable no-op. Patterns are closed polygons of horizontal legs; FlyPattern turns
// before each leg as the orientation rule asks, never after the last one (the published
// convention: the heading is set for the leg about to be flown).
#ifndef UAVFARM_DATASETS_GENERATOR_PLAN_H_
#define UAVFARM_DATASETS_GENERATOR_PLAN_H_

#include <vector>

#include "absl/status/status.h"
#include "uavfarm/v1/task.pb.h"

namespace uavfarm::datasets::gen {

// The four compass directions; the value times 90 is the heading in degrees.
enum class Compass { kNorth = 0, kEast = 1, kSouth = 2, kWest = 3 };

double HeadingDeg(Compass c);
Compass Rotate(Compass c, int quarter_turns_clockwise);
// Unit world displacement [north, east] of a compass direction.
void UnitVector(Compass c, double* north, double* east);

// Rounds to the 1 cm / 0.01 degree grid the suites are written on, so a file reads back
// exactly what was generated (and -0 never appears).
double RoundToGrid(double v);

// One horizontal leg of a pattern, world frame, metres.
struct Leg {
  double north = 0;
  double east = 0;
};

// How the vehicle is headed while it flies the legs of a pattern.
enum class Orientation {
  kKeep,      // No turns: the heading the vehicle already has.
  kAlong,     // Facing the direction of motion on every leg.
  kOpposite,  // Facing away from the direction of motion.
  kInward,    // Perpendicular to the motion, toward the pattern's interior (examining it).
};

// A rectangle starting with `first`, turning right (clockwise seen from above) or left at each
// corner; the legs along `first` are `first_len` long, the others `second_len`.
std::vector<Leg> Rectangle(Compass first, bool clockwise, double first_len, double second_len);

// The paper's reverse rule: the legs in reverse order, each in the opposite direction — the
// same polygon flown backwards from the same start.
std::vector<Leg> Reversed(const std::vector<Leg>& legs);

// The pattern mirrored across the north-south (X) axis: east components negated.
std::vector<Leg> MirroredAcrossX(const std::vector<Leg>& legs);

// Signed area of the closed polygon the legs trace (positive = clockwise seen from above, the
// interior on the right of the motion). Zero for an open or degenerate path.
double SignedAreaClockwise(const std::vector<Leg>& legs);

// The heading (degrees, [0, 360)) of a horizontal displacement.
double HeadingOfLeg(const Leg& leg);

class FlightPlan {
 public:
  // Starts at `start` (x, y, z, yaw); no transitions yet.
  explicit FlightPlan(const v1::State& start);

  // Appends a world-frame translation when any component is non-zero.
  void Move(double north, double east, double down);
  // Appends a turn by `dyaw` degrees (clockwise positive) when it is non-zero.
  void Turn(double dyaw);
  // Turns the shorter way to `heading_deg`; nothing when already there.
  void Face(double heading_deg);
  // Take-off as the published advanced tasks record it (a 1.5 m rise), then a climb.
  void TakeOffAndClimb(double climb_m);
  // Flies a closed pattern with the given orientation rule. kInward needs a closed polygon with
  // non-zero area; anything else is InvalidArgument.
  absl::Status FlyPattern(const std::vector<Leg>& legs, Orientation orientation);

  const v1::State& state() const { return state_; }
  const std::vector<v1::Action>& actions() const { return actions_; }

 private:
  v1::State state_;
  std::vector<v1::Action> actions_;
};

// The take-off rise the published advanced ground truth starts with.
inline constexpr double kTakeOffRiseM = 1.5;

}  // namespace uavfarm::datasets::gen

#endif  // UAVFARM_DATASETS_GENERATOR_PLAN_H_
