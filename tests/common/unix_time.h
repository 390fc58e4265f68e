// At: the wall time `unix_seconds` after the Unix epoch, so tests can drive the journal's clock
// with small readable numbers ("leased at 10, expires at 40") instead of real dates.
#ifndef UAVFARM_TESTS_COMMON_UNIX_TIME_H_
#define UAVFARM_TESTS_COMMON_UNIX_TIME_H_

#include "absl/time/time.h"

namespace uavfarm {

inline absl::Time At(double unix_seconds) {
  return absl::UnixEpoch() + absl::Seconds(unix_seconds);
}

}  // namespace uavfarm

#endif  // UAVFARM_TESTS_COMMON_UNIX_TIME_H_
