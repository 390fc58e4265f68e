#include "sim_worker/physics/noise.h"

#include <cmath>

#include "absl/strings/str_format.h"
#include "base/angles.h"
#include "base/random.h"

namespace uavfarm::physics {
namespace {

uint64_t Rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

}  // namespace

absl::StatusOr<NoiseProfile> FindNoiseProfile(absl::string_view name) {
  if (name.empty() || name == "off") return NoiseProfile{"off", 0, 0, 0};
  if (name == "airsim-like") return NoiseProfile{"airsim-like", 0.1, 0.1, 0.5};
  return absl::NotFoundError(
      absl::StrFormat("unknown noise profile '%s' (known: off, airsim-like)", name));
}

Rng::Rng(uint64_t seed) {
  for (uint64_t& word : s_) word = base::SplitMix64Next(&seed);
}

uint64_t Rng::Next() {
  const uint64_t result = Rotl(s_[1] * 5, 7) * 9;
  const uint64_t t = s_[1] << 17;
  s_[2] ^= s_[0];
  s_[3] ^= s_[1];
  s_[1] ^= s_[2];
  s_[0] ^= s_[3];
  s_[2] ^= t;
  s_[3] = Rotl(s_[3], 45);
  return result;
}

double Rng::Uniform() { return (static_cast<double>(Next() >> 11) + 0.5) * 0x1.0p-53; }

double Rng::Gaussian() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  const double r = std::sqrt(-2.0 * std::log(Uniform()));
  const double theta = 2.0 * M_PI * Uniform();
  spare_ = r * std::sin(theta);
  has_spare_ = true;
  return r * std::cos(theta);
}

uint64_t DeriveSeed(uint64_t seed, uint64_t stream) {
  return base::SplitMix64(seed ^ (0xd1b54a32d192ed03ULL * (stream + 1)));
}

SensorNoise::SensorNoise(NoiseProfile profile, uint64_t seed)
    : profile_(std::move(profile)), rng_(seed) {}

v1::State SensorNoise::Observe(const v1::State& truth) {
  if (!profile_.enabled()) return truth;
  v1::State s = truth;
  s.set_x(truth.x() + profile_.horizontal_sigma_m * rng_.Gaussian());
  s.set_y(truth.y() + profile_.horizontal_sigma_m * rng_.Gaussian());
  s.set_z(truth.z() + profile_.vertical_sigma_m * rng_.Gaussian());
  s.set_yaw(base::WrapDeg360(truth.yaw() + profile_.yaw_sigma_deg * rng_.Gaussian()));
  return s;
}

}  // namespace uavfarm::physics
