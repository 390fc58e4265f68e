// SplitMix64 (Steele, Lea and Flood 2014, with the constants of Vigna's splitmix64.c): the farm's
// seed mixer and its small generator, and the derivation of a sub-seed from a seed and a name.
//
// Contract: every function gives the same value on every platform, compiler and version, since
// a sweep's seed selects every random draw through them and re-running it must reproduce its
// results byte for byte. Only integer arithmetic (no std:: distributions, whose results differ
// between standard libraries).
#ifndef UAVFARM_BASE_RANDOM_H_
#define UAVFARM_BASE_RANDOM_H_

#include <cstdint>

#include "absl/strings/string_view.h"

namespace uavfarm::base {

// The generator's state increment (2^64 / golden ratio, odd).
inline constexpr uint64_t kSplitMix64Gamma = 0x9e3779b97f4a7c15ull;

// SplitMix64's output function alone: a bijection of 64-bit values in which every input bit
// affects every output bit (a finalizer, e.g. of a hash; no state step).
constexpr uint64_t SplitMix64Mix(uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

// One step of the generator: advances `*state` by the gamma and returns the output for the new
// state. A generator is a uint64_t seeded with any value.
constexpr uint64_t SplitMix64Next(uint64_t* state) {
  *state += kSplitMix64Gamma;
  return SplitMix64Mix(*state);
}

// The stateless form, a seed mixer: the first output of a generator seeded with `x`
// (SplitMix64Mix(x + gamma)). SplitMix64(0) is 0xe220a8397b1dcdaf.
constexpr uint64_t SplitMix64(uint64_t x) { return SplitMix64Mix(x + kSplitMix64Gamma); }

// A stable seed for the part of a computation named `label` (a task id, a stream name):
// SplitMix64(seed ^ Fnv1a64(label)), so each part gets its own stream and all of them follow
// from one seed.
uint64_t DeriveSeed(uint64_t seed, absl::string_view label);

}  // namespace uavfarm::base

#endif  // UAVFARM_BASE_RANDOM_H_
