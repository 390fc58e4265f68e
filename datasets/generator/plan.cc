#include "datasets/generator/plan.h"

#include <cmath>

#include "absl/strings/str_cat.h"
#include "base/angles.h"

namespace uavfarm::datasets::gen {

double HeadingDeg(Compass c) { return 90.0 * static_cast<int>(c); }

Compass Rotate(Compass c, int quarter_turns_clockwise) {
  const int v = ((static_cast<int>(c) + quarter_turns_clockwise) % 4 + 4) % 4;
  return static_cast<Compass>(v);
}

void UnitVector(Compass c, double* north, double* east) {
  static constexpr double kNorth[] = {1, 0, -1, 0};
  static constexpr double kEast[] = {0, 1, 0, -1};
  *north = kNorth[static_cast<int>(c)];
  *east = kEast[static_cast<int>(c)];
}

double RoundToGrid(double v) {
  const double r = std::round(v * 100.0) / 100.0;
  return r == 0 ? 0.0 : r;  // Folds -0 into 0.
}

std::vector<Leg> Rectangle(Compass first, bool clockwise, double first_len, double second_len) {
  std::vector<Leg> legs;
  Compass dir = first;
  for (int i = 0; i < 4; ++i) {
    double n, e;
    UnitVector(dir, &n, &e);
    const double len = i % 2 == 0 ? first_len : second_len;
    legs.push_back({RoundToGrid(n * len), RoundToGrid(e * len)});
    dir = Rotate(dir, clockwise ? 1 : -1);
  }
  return legs;
}

std::vector<Leg> Reversed(const std::vector<Leg>& legs) {
  std::vector<Leg> out;
  for (auto it = legs.rbegin(); it != legs.rend(); ++it) {
    out.push_back({RoundToGrid(-it->north), RoundToGrid(-it->east)});
  }
  return out;
}

std::vector<Leg> MirroredAcrossX(const std::vector<Leg>& legs) {
  std::vector<Leg> out;
  for (const Leg& l : legs) out.push_back({l.north, RoundToGrid(-l.east)});
  return out;
}

double SignedAreaClockwise(const std::vector<Leg>& legs) {
  // Shoelace on (east, north) as (X, Y): counter-clockwise is positive there, so negate.
  double x = 0, y = 0, twice_area = 0;
  for (const Leg& l : legs) {
    const double nx = x + l.east, ny = y + l.north;
    twice_area += x * ny - nx * y;
    x = nx, y = ny;
  }
  if (std::abs(x) > 1e-9 || std::abs(y) > 1e-9) return 0;  // Not closed.
  return -twice_area / 2;
}

double HeadingOfLeg(const Leg& leg) {
  double h = std::atan2(leg.east, leg.north) * 180.0 / M_PI;
  if (h < 0) h += 360.0;
  return RoundToGrid(h);
}

FlightPlan::FlightPlan(const v1::State& start) : state_(start) {}

void FlightPlan::Move(double north, double east, double down) {
  north = RoundToGrid(north), east = RoundToGrid(east), down = RoundToGrid(down);
  if (north == 0 && east == 0 && down == 0) return;
  v1::Action& a = actions_.emplace_back();
  a.set_dx(north), a.set_dy(east), a.set_dz(down);
  state_.set_x(RoundToGrid(state_.x() + north));
  state_.set_y(RoundToGrid(state_.y() + east));
  state_.set_z(RoundToGrid(state_.z() + down));
}

void FlightPlan::Turn(double dyaw) {
  dyaw = RoundToGrid(base::WrapDeg180(dyaw));
  if (dyaw == 0) return;
  actions_.emplace_back().set_dyaw(dyaw);
  state_.set_yaw(RoundToGrid(base::WrapDeg360(state_.yaw() + dyaw)));
}

void FlightPlan::Face(double heading_deg) { Turn(heading_deg - state_.yaw()); }

void FlightPlan::TakeOffAndClimb(double climb_m) {
  Move(0, 0, -kTakeOffRiseM);
  Move(0, 0, -climb_m);
}

absl::Status FlightPlan::FlyPattern(const std::vector<Leg>& legs, Orientation orientation) {
  const double area = SignedAreaClockwise(legs);
  if (orientation == Orientation::kInward && area == 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("an inward-facing pattern needs a closed polygon with an interior; got ",
                     legs.size(), " legs that do not enclose an area"));
  }
  for (const Leg& leg : legs) {
    const double along = HeadingOfLeg(leg);
    switch (orientation) {
      case Orientation::kKeep: break;
      case Orientation::kAlong: Face(along); break;
      case Orientation::kOpposite: Face(along + 180); break;
      case Orientation::kInward: Face(along + (area > 0 ? 90 : -90)); break;
    }
    Move(leg.north, leg.east, 0);
  }
  return absl::OkStatus();
}

}  // namespace uavfarm::datasets::gen
