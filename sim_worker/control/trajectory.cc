#include "sim_worker/control/trajectory.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_format.h"
#include "base/angles.h"

namespace uavfarm::control {

SpeedProfile::SpeedProfile(double length, double cruise, double accel, double smoothing_s)
    : length_(std::max(0.0, length)),
      cruise_(cruise),
      accel_(accel),
      window_(std::max(0.0, smoothing_s)) {
  if (length_ <= 0 || cruise_ <= 0 || accel_ <= 0) {
    window_ = 0;
    return;
  }
  const double ramp_length = cruise_ * cruise_ / accel_;  // Both ramps together.
  if (ramp_length >= length_) {
    cruise_ = std::sqrt(length_ * accel_);  // Peak speed of the triangle.
    t_ramp_ = cruise_ / accel_;
    t_cruise_ = 0;
  } else {
    t_ramp_ = cruise_ / accel_;
    t_cruise_ = (length_ - ramp_length) / cruise_;
  }
  duration_ = 2 * t_ramp_ + t_cruise_;
}

void SpeedProfile::RawAt(double t, double* s, double* v, double* a) const {
  if (t <= 0) {
    *s = 0, *v = 0, *a = 0;
  } else if (duration_ <= 0 || t >= duration_) {
    *s = length_, *v = 0, *a = 0;
  } else if (t < t_ramp_) {
    *s = 0.5 * accel_ * t * t, *v = accel_ * t, *a = accel_;
  } else if (t < t_ramp_ + t_cruise_) {
    const double tc = t - t_ramp_;
    *s = 0.5 * accel_ * t_ramp_ * t_ramp_ + cruise_ * tc, *v = cruise_, *a = 0;
  } else {
    const double td = duration_ - t;  // Time left: mirror of the start ramp.
    *s = length_ - 0.5 * accel_ * td * td, *v = accel_ * td, *a = -accel_;
  }
}

double SpeedProfile::RawIntegral(double t) const {
  if (t <= 0) return 0;
  if (duration_ <= 0) return length_ * t;
  const double t1 = t_ramp_, t2 = t_ramp_ + t_cruise_, d = duration_;
  const double s1 = 0.5 * accel_ * t1 * t1;
  const double at_t1 = accel_ * t1 * t1 * t1 / 6;
  if (t < t1) return accel_ * t * t * t / 6;
  const double at_t2 = at_t1 + s1 * (t2 - t1) + 0.5 * cruise_ * (t2 - t1) * (t2 - t1);
  if (t < t2) {
    const double tau = t - t1;
    return at_t1 + s1 * tau + 0.5 * cruise_ * tau * tau;
  }
  auto braking = [&](double u) {  // Integral over [t2, u] of L - a (d - x)^2 / 2.
    const double a = d - t2, b = d - u;
    return length_ * (u - t2) - accel_ / 6 * (a * a * a - b * b * b);
  };
  if (t < d) return at_t2 + braking(t);
  return at_t2 + braking(d) + length_ * (t - d);
}

void SpeedProfile::At(double t, double* s, double* v, double* a) const {
  if (window_ <= 0) {
    RawAt(t, s, v, a);
    return;
  }
  if (t >= duration()) {
    *s = length_, *v = 0, *a = 0;
    return;
  }
  double s0, v0, a0, s1, v1, a1;
  RawAt(t, &s1, &v1, &a1);
  RawAt(t - window_, &s0, &v0, &a0);
  *s = (RawIntegral(t) - RawIntegral(t - window_)) / window_;
  *v = (s1 - s0) / window_;
  *a = (v1 - v0) / window_;
}

absl::StatusOr<PathTrajectory> PathTrajectory::Create(const std::vector<Eigen::Vector3d>& points,
                                                      double cruise_speed_mps,
                                                      double accel_mps2, double smoothing_s) {
  if (points.empty()) return absl::InvalidArgumentError("path needs at least one point");
  if (!std::isfinite(cruise_speed_mps) || cruise_speed_mps <= 0) {
    return absl::InvalidArgumentError(
        absl::StrFormat("speed must be a positive finite number, got %g", cruise_speed_mps));
  }
  if (!std::isfinite(accel_mps2) || accel_mps2 <= 0) {
    return absl::InvalidArgumentError(
        absl::StrFormat("acceleration must be positive and finite, got %g", accel_mps2));
  }
  PathTrajectory path;
  for (size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) {
      return absl::InvalidArgumentError(absl::StrFormat("path point %d is not finite", i));
    }
    if (!path.points_.empty() && (points[i] - path.points_.back()).norm() < 1e-9) continue;
    const double prior = path.points_.empty()
                             ? 0.0
                             : path.cumulative_.back() + (points[i] - path.points_.back()).norm();
    path.points_.push_back(points[i]);
    path.cumulative_.push_back(prior);
  }
  path.profile_ =
      SpeedProfile(path.cumulative_.back(), cruise_speed_mps, accel_mps2, smoothing_s);
  return path;
}

PathTrajectory::Sample PathTrajectory::At(double t) const {
  double s, v, a;
  profile_.At(t, &s, &v, &a);
  if (points_.size() == 1 || s >= cumulative_.back()) {
    return {points_.back(), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  }
  // Segment holding arc length s.
  size_t seg = std::upper_bound(cumulative_.begin(), cumulative_.end(), s) - cumulative_.begin();
  seg = std::clamp<size_t>(seg, 1, points_.size() - 1);
  const Eigen::Vector3d& p0 = points_[seg - 1];
  const Eigen::Vector3d dir = (points_[seg] - p0).normalized();
  return {p0 + dir * (s - cumulative_[seg - 1]), dir * v, dir * a};
}

double ShortestTurnDeg(double from_deg, double to_deg) {
  return base::WrapDeg180(to_deg - from_deg);
}

YawTrajectory::YawTrajectory(double start_deg, double delta_deg, double max_rate_dps,
                             double accel_dps2, double smoothing_s)
    : start_deg_(start_deg),
      sign_(delta_deg < 0 ? -1.0 : 1.0),
      profile_(std::abs(delta_deg), max_rate_dps, accel_dps2, smoothing_s) {}

void YawTrajectory::At(double t, double* yaw_deg, double* rate_dps) const {
  double s, v, a;
  profile_.At(t, &s, &v, &a);
  *yaw_deg = start_deg_ + sign_ * s;
  *rate_dps = sign_ * v;
}

}  // namespace uavfarm::control
