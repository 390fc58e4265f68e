// Angle wrapping at the boundaries the farm depends on: a half turn is +180 (never -180), a
// heading is in [0, 360), and any size of input wraps in one step.
#include "base/angles.h"

#include <cmath>
#include <limits>

#include "gtest/gtest.h"

namespace uavfarm::base {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

TEST(WrapDeg180, HalfTurnIsPlus180) {
  EXPECT_EQ(WrapDeg180(180), 180);
  EXPECT_EQ(WrapDeg180(-180), 180);
  EXPECT_EQ(WrapDeg180(540), 180);
  EXPECT_EQ(WrapDeg180(-540), 180);
  EXPECT_EQ(WrapDeg180(std::nextafter(-180.0, 0.0)), std::nextafter(-180.0, 0.0));
  EXPECT_EQ(WrapDeg180(std::nextafter(180.0, 360.0)), std::nextafter(180.0, 360.0) - 360);
}

TEST(WrapDeg180, WrapsAnySizeExactly) {
  EXPECT_EQ(WrapDeg180(0), 0);
  EXPECT_EQ(WrapDeg180(90), 90);
  EXPECT_EQ(WrapDeg180(190), -170);
  EXPECT_EQ(WrapDeg180(-190), 170);
  EXPECT_EQ(WrapDeg180(360), 0);
  EXPECT_EQ(WrapDeg180(-541), 179);
  EXPECT_EQ(WrapDeg180(720 + 45), 45);
  EXPECT_EQ(WrapDeg180(359.999), 359.999 - 360);  // Exact: no rounding on the way.
  EXPECT_EQ(WrapDeg180(-0.1), -0.1);
  EXPECT_EQ(WrapDeg180(1e6 + 0.25), 280.25 - 360);
}

TEST(WrapDeg360, HeadingIsInZeroTo360) {
  EXPECT_EQ(WrapDeg360(0), 0);
  EXPECT_EQ(WrapDeg360(360), 0);
  EXPECT_EQ(WrapDeg360(-360), 0);
  EXPECT_EQ(WrapDeg360(540), 180);
  EXPECT_EQ(WrapDeg360(-540), 180);
  EXPECT_EQ(WrapDeg360(-90), 270);
  EXPECT_EQ(WrapDeg360(180), 180);
  EXPECT_EQ(WrapDeg360(-180), 180);
  EXPECT_EQ(WrapDeg360(359.999), 359.999);
  EXPECT_EQ(WrapDeg360(720 + 45), 45);
  // A negative angle too small to survive the + 360 gives 0, never 360.
  EXPECT_EQ(WrapDeg360(-1e-20), 0);
  EXPECT_EQ(WrapDeg360(-std::ldexp(1.0, -45)), 0);
  EXPECT_LT(WrapDeg360(std::nextafter(360.0, 0.0)), 360);
}

TEST(WrapDeg, NegativeZeroStaysNegativeZero) {
  // Equal to 0, but the sign survives (fmod keeps it), as every copy replaced here did.
  EXPECT_TRUE(std::signbit(WrapDeg180(-0.0)));
  EXPECT_TRUE(std::signbit(WrapDeg360(-0.0)));
  EXPECT_TRUE(std::signbit(WrapDeg180(-360)));
  EXPECT_TRUE(std::signbit(WrapDeg360(-720)));
  EXPECT_FALSE(std::signbit(WrapDeg180(360)));
  EXPECT_FALSE(std::signbit(WrapDeg360(360)));
}

TEST(WrapDeg, NonFiniteGivesNaN) {
  for (double v : {kInf, -kInf, std::nan("")}) {
    EXPECT_TRUE(std::isnan(WrapDeg180(v))) << v;
    EXPECT_TRUE(std::isnan(WrapDeg360(v))) << v;
  }
}

}  // namespace
}  // namespace uavfarm::base
