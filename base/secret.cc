#include "base/secret.h"

#include <cstddef>

namespace uavfarm::base {

bool SecretEquals(absl::string_view given, absl::string_view expected) {
  // One pass over `given`, folding every difference into `diff` without branching on it; the
  // volatile keeps the compiler from turning the fold into an early exit. A length mismatch is
  // a difference like any other, and `expected` is read cyclically so the pass never stops early.
  volatile unsigned char diff = given.size() == expected.size() ? 0 : 1;
  const size_t n = expected.size();
  for (size_t i = 0; i < given.size(); ++i) {
    const unsigned char want = n == 0 ? 0 : static_cast<unsigned char>(expected[i % n]);
    diff = diff | (static_cast<unsigned char>(given[i]) ^ want);
  }
  return diff == 0;
}

}  // namespace uavfarm::base
