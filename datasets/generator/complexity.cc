#include "datasets/generator/complexity.h"

#include <algorithm>
#include <cmath>

#include "base/angles.h"

namespace uavfarm::datasets::gen {
namespace {

constexpr double kEps = 1e-6;

bool Near(double a, double b) { return std::abs(a - b) < kEps; }

bool SameHeading(double a, double b) { return std::abs(base::WrapDeg180(a - b)) < kEps; }

struct Point {
  double north, east, down;
};

bool SameLoop(const FoundLoop& a, const FoundLoop& b) {
  if (!Near(a.start_north, b.start_north) || !Near(a.start_east, b.start_east) ||
      !Near(a.height_down, b.height_down) || a.leg_north.size() != b.leg_north.size()) {
    return false;
  }
  for (size_t i = 0; i < a.leg_north.size(); ++i) {
    if (!Near(a.leg_north[i], b.leg_north[i]) || !Near(a.leg_east[i], b.leg_east[i]) ||
        !SameHeading(a.heading_deg[i], b.heading_deg[i])) {
      return false;
    }
  }
  return true;
}

// Two lobes of an 8: same start and height, footprints meeting in exactly that point.
bool FormFigureEight(const FoundLoop& a, const FoundLoop& b) {
  if (!Near(a.start_north, b.start_north) || !Near(a.start_east, b.start_east) ||
      !Near(a.height_down, b.height_down)) {
    return false;
  }
  const double lo_n = std::max(a.min_north, b.min_north), hi_n = std::min(a.max_north, b.max_north);
  const double lo_e = std::max(a.min_east, b.min_east), hi_e = std::min(a.max_east, b.max_east);
  return Near(lo_n, hi_n) && Near(lo_e, hi_e) && Near(lo_n, a.start_north) &&
         Near(lo_e, a.start_east);
}

}  // namespace

ComplexityFeatures AnalyzeGroundTruth(const google::protobuf::RepeatedPtrField<v1::Action>& gt) {
  ComplexityFeatures f;
  double heading = 0;
  Point pos{0, 0, 0};
  std::vector<Point> points = {pos};            // Positions since the last loop closed.
  std::vector<double> legs_n, legs_e, headings;  // Legs since the last loop closed.
  for (const v1::Action& a : gt) {
    if (std::abs(a.dyaw()) > kEps) {
      f.heading_changes = true;
      heading = base::WrapDeg360(heading + a.dyaw());
    }
    pos.down += a.dz();
    const bool horizontal = std::abs(a.dx()) > kEps || std::abs(a.dy()) > kEps;
    if (!horizontal) {
      // A vertical move starts the path afresh at the new height.
      if (std::abs(a.dz()) > kEps) {
        points = {pos};
        legs_n.clear(), legs_e.clear(), headings.clear();
      }
      continue;
    }
    pos.north += a.dx(), pos.east += a.dy();
    legs_n.push_back(a.dx()), legs_e.push_back(a.dy()), headings.push_back(heading);
    points.push_back(pos);
    const size_t last = points.size() - 1;
    for (size_t j = 0; j + 3 <= last; ++j) {
      if (!Near(points[j].north, pos.north) || !Near(points[j].east, pos.east)) continue;
      FoundLoop loop;
      loop.start_north = points[j].north, loop.start_east = points[j].east;
      loop.height_down = points[j].down;
      loop.min_north = loop.max_north = points[j].north;
      loop.min_east = loop.max_east = points[j].east;
      for (size_t k = j; k < last; ++k) {
        loop.leg_north.push_back(legs_n[k]), loop.leg_east.push_back(legs_e[k]);
        loop.heading_deg.push_back(headings[k]);
        loop.min_north = std::min(loop.min_north, points[k + 1].north);
        loop.max_north = std::max(loop.max_north, points[k + 1].north);
        loop.min_east = std::min(loop.min_east, points[k + 1].east);
        loop.max_east = std::max(loop.max_east, points[k + 1].east);
      }
      f.loops.push_back(std::move(loop));
      points = {pos};
      legs_n.clear(), legs_e.clear(), headings.clear();
      break;
    }
  }
  // Group loops into shapes (a figure-8's two lobes are one shape) and compare each with the
  // first.
  std::vector<std::vector<const FoundLoop*>> shapes;
  for (size_t i = 0; i < f.loops.size(); ++i) {
    if (i + 1 < f.loops.size() && FormFigureEight(f.loops[i], f.loops[i + 1])) {
      shapes.push_back({&f.loops[i], &f.loops[i + 1]});
      ++f.figure_eights;
      ++i;
    } else {
      shapes.push_back({&f.loops[i]});
    }
  }
  for (size_t s = 1; s < shapes.size(); ++s) {
    bool same = shapes[s].size() == shapes[0].size();
    for (size_t k = 0; same && k < shapes[s].size(); ++k) {
      same = SameLoop(*shapes[s][k], *shapes[0][k]);
    }
    if (!same) f.transformed = true;
  }
  return f;
}

v1::Complexity ComplexityFromFeatures(const ComplexityFeatures& f) {
  if (!f.heading_changes) return v1::COMPLEXITY_LOW;
  const int level = 2 + (f.figure_eights > 0 ? 1 : 0) + (f.transformed ? 2 : 0);
  return static_cast<v1::Complexity>(std::min(level, static_cast<int>(v1::COMPLEXITY_VERY_HIGH)));
}

v1::Complexity ComplexityOfGroundTruth(const google::protobuf::RepeatedPtrField<v1::Action>& gt) {
  return ComplexityFromFeatures(AnalyzeGroundTruth(gt));
}

std::string ComplexityName(v1::Complexity c) {
  switch (c) {
    case v1::COMPLEXITY_LOW: return "Low";
    case v1::COMPLEXITY_MEDIUM: return "Medium";
    case v1::COMPLEXITY_HIGH: return "High";
    case v1::COMPLEXITY_VERY_HIGH: return "Very High";
    default: return "unlabelled";
  }
}

}  // namespace uavfarm::datasets::gen
