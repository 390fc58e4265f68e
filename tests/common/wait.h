// WaitFor: polls for a condition that another thread (or process) is to make true, with a
// deadline, so that a test whose condition never comes fails naming what it waited for instead
// of hanging until ctest kills it. The deadline bounds a wait that must end; it is not a timing
// assertion, so it is generous (a minute by default) and a loaded machine does not trip it.
#ifndef UAVFARM_TESTS_COMMON_WAIT_H_
#define UAVFARM_TESTS_COMMON_WAIT_H_

#include <functional>
#include <string>

#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "gtest/gtest.h"

namespace uavfarm {

inline constexpr absl::Duration kWaitForDefaultTimeout = absl::Minutes(1);

// True once `done` returns true; a failure saying "timed out after <timeout> waiting for
// <what>" if it has not by then. Use as ASSERT_TRUE(WaitFor(...)) or EXPECT_TRUE(WaitFor(...)).
inline ::testing::AssertionResult WaitFor(const std::function<bool()>& done,
                                          const std::string& what,
                                          absl::Duration timeout = kWaitForDefaultTimeout,
                                          absl::Duration poll = absl::Milliseconds(1)) {
  const absl::Time give_up = absl::Now() + timeout;
  while (!done()) {
    if (absl::Now() > give_up) {
      return ::testing::AssertionFailure()
             << "timed out after " << absl::FormatDuration(timeout) << " waiting for " << what;
    }
    absl::SleepFor(poll);
  }
  return ::testing::AssertionSuccess();
}

}  // namespace uavfarm

#endif  // UAVFARM_TESTS_COMMON_WAIT_H_
