// Deterministic randomness for the synthetic LLM: a stable 64-bit hash of request material and
// a small generator seeded from it.
//
// Contract: the same input bytes give the same hash and the same stream on every platform,
// process and version of this file (no absl::Hash, no std:: distributions, whose results vary
// between standard libraries). Never seeded from a clock.
#ifndef UAVFARM_LLM_GATEWAY_PROVIDERS_SYNTHETIC_SEEDED_RANDOM_H_
#define UAVFARM_LLM_GATEWAY_PROVIDERS_SYNTHETIC_SEEDED_RANDOM_H_

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "absl/strings/string_view.h"
#include "base/hash.h"

namespace uavfarm::synthetic {

// Accumulates a 64-bit FNV-1a hash (base/hash.h); each Add() of bytes is length-prefixed so
// ("ab","c") != ("a","bc"), numbers are added as their 8 little-endian bytes.
class StableHash {
 public:
  StableHash& Add(absl::string_view bytes);
  StableHash& Add(uint64_t value);
  StableHash& Add(double value);
  uint64_t value() const;  // Finalized (avalanche-mixed) hash.

 private:
  base::Fnv1a64Hasher fnv_;
};

// splitmix64 (base/random.h): small, fast, statistically adequate for sampling an error model.
class SeededRandom {
 public:
  explicit SeededRandom(uint64_t seed) : state_(seed) {}

  uint64_t Next();
  double Uniform();                 // In [0, 1).
  bool Bernoulli(double p);         // True with probability p (clamped to [0, 1]).
  int UniformInt(int n);            // In [0, n); n must be > 0.
  double StandardNormal();          // Box-Muller.
  // Index drawn in proportion to non-negative weights; -1 when every weight is 0.
  int Weighted(const std::vector<double>& weights);

 private:
  uint64_t state_;
};

}  // namespace uavfarm::synthetic

#endif  // UAVFARM_LLM_GATEWAY_PROVIDERS_SYNTHETIC_SEEDED_RANDOM_H_
