// A small deterministic random source for the task generator.
//
// SplitMix64 with integer-only draws: the standard library's distributions are
// implementation-defined, and a suite file must regenerate byte-identically on any compiler.
#ifndef UAVFARM_DATASETS_GENERATOR_RNG_H_
#define UAVFARM_DATASETS_GENERATOR_RNG_H_

#include <cstdint>
#include <vector>

#include "absl/strings/string_view.h"
#include "base/hash.h"
#include "base/random.h"

namespace uavfarm::datasets::gen {

class Rng {
 public:
  explicit Rng(uint64_t seed) : state_(seed) {}

  uint64_t Next() { return base::SplitMix64Next(&state_); }
  // Uniform in [0, n); n > 0. (The modulo bias is below 2^-50 for the small n used here.)
  int Below(int n) { return static_cast<int>(Next() % static_cast<uint64_t>(n)); }
  // Uniform integer in [lo, hi].
  int Between(int lo, int hi) { return lo + Below(hi - lo + 1); }
  bool Coin() { return (Next() & 1) != 0; }
  template <typename T>
  const T& Pick(const std::vector<T>& items) {
    return items[Below(static_cast<int>(items.size()))];
  }

 private:
  uint64_t state_;
};

// The seed of draw `attempt` of task `index` of `family` under suite seed `seed`.
inline uint64_t TaskDrawSeed(uint64_t seed, absl::string_view family, int index, int attempt) {
  Rng mix(seed ^ base::Fnv1a64(family) ^ (static_cast<uint64_t>(index) * 0xA0761D6478BD642Full) ^
          (static_cast<uint64_t>(attempt) * 0xE7037ED1A0B428DBull));
  mix.Next();
  return mix.Next();
}

}  // namespace uavfarm::datasets::gen

#endif  // UAVFARM_DATASETS_GENERATOR_RNG_H_
