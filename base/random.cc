#include "base/random.h"

#include "base/hash.h"

namespace uavfarm::base {

uint64_t DeriveSeed(uint64_t seed, absl::string_view label) {
  return SplitMix64(seed ^ Fnv1a64(label));
}

}  // namespace uavfarm::base
