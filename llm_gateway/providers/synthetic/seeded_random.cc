#include "llm_gateway/providers/synthetic/seeded_random.h"

#include <cstring>

#include "base/random.h"

namespace uavfarm::synthetic {

StableHash& StableHash::Add(uint64_t value) {
  for (int i = 0; i < 8; ++i) fnv_.UpdateByte(static_cast<unsigned char>(value >> (8 * i)));
  return *this;
}

StableHash& StableHash::Add(absl::string_view bytes) {
  Add(static_cast<uint64_t>(bytes.size()));
  fnv_.Update(bytes);
  return *this;
}

StableHash& StableHash::Add(double value) {
  uint64_t bits = 0;
  static_assert(sizeof(bits) == sizeof(value), "double is 64 bits");
  std::memcpy(&bits, &value, sizeof(bits));
  return Add(bits);
}

uint64_t StableHash::value() const { return base::SplitMix64Mix(fnv_.value()); }

uint64_t SeededRandom::Next() { return base::SplitMix64Next(&state_); }

double SeededRandom::Uniform() { return static_cast<double>(Next() >> 11) * 0x1.0p-53; }

bool SeededRandom::Bernoulli(double p) {
  if (p <= 0) return false;
  if (p >= 1) return true;
  return Uniform() < p;
}

int SeededRandom::UniformInt(int n) {
  return static_cast<int>(Uniform() * static_cast<double>(n));
}

double SeededRandom::StandardNormal() {
  double u1 = Uniform();
  const double u2 = Uniform();
  if (u1 < 1e-300) u1 = 1e-300;
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

int SeededRandom::Weighted(const std::vector<double>& weights) {
  double total = 0;
  for (double w : weights) total += w > 0 ? w : 0;
  if (total <= 0) return -1;
  double pick = Uniform() * total;
  int last = -1;
  for (size_t i = 0; i < weights.size(); ++i) {
    if (weights[i] <= 0) continue;
    last = static_cast<int>(i);
    if (pick < weights[i]) return last;
    pick -= weights[i];
  }
  return last;
}

}  // namespace uavfarm::synthetic
