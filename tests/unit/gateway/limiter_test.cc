#include "llm_gateway/limiter.h"

#include <algorithm>
#include <atomic>
#include <optional>
#include <thread>
#include <vector>

#include "absl/synchronization/mutex.h"
#include "gtest/gtest.h"
#include "llm_gateway/retry.h"
#include "tests/common/wait.h"

namespace uavfarm::gateway {
namespace {

// Non-blocking acquire: a deadline of "now" makes Acquire a try.
absl::StatusOr<Permit> Try(RateLimiter& limiter, ManualClock& clock, const std::string& sweep,
                           int64_t tokens) {
  return limiter.Acquire(sweep, tokens, clock.Now());
}

// Max number of events (or summed weights) inside any half-open window [t, t + w).
template <typename Event>
double MaxInWindow(const std::vector<Event>& events, absl::Duration w) {
  double best = 0;
  for (size_t i = 0; i < events.size(); ++i) {
    double sum = 0;
    for (size_t j = i; j < events.size() && events[j].at < events[i].at + w; ++j) {
      sum += events[j].weight;
    }
    best = std::max(best, sum);
  }
  return best;
}

struct Event {
  absl::Time at;
  double weight;
};

TEST(Limiter, NeverExceedsRpmInAnySlidingWindowAndUsesItFully) {
  ManualClock clock;
  LimiterOptions o;
  o.profile = "p";
  o.rpm = 20;
  o.window = absl::Seconds(60);
  o.max_concurrency = 1000;
  RateLimiter limiter(o, &clock);
  std::vector<Event> admitted;
  const absl::Time start = clock.Now();
  // 5x overload for 10 windows: 100 attempts per window, spread over time.
  for (int tick = 0; tick < 10 * 600; ++tick) {
    for (int k = 0; k < (tick % 6 == 0 ? 1 : 0); ++k) {
      absl::StatusOr<Permit> p = Try(limiter, clock, "s", 1);
      if (p.ok()) {
        admitted.push_back({clock.Now(), 1});
        limiter.Release(*p, AttemptResult::kSuccess, 1);
      }
    }
    clock.Advance(absl::Milliseconds(100));
  }
  EXPECT_LE(MaxInWindow(admitted, o.window), o.rpm);
  const double windows = absl::ToDoubleSeconds(clock.Now() - start) / 60;
  EXPECT_GE(admitted.size(), 0.95 * o.rpm * windows);
}

TEST(Limiter, NeverExceedsTpmAfterReconciliation) {
  ManualClock clock;
  LimiterOptions o;
  o.profile = "p";
  o.tpm = 1000;
  o.window = absl::Seconds(10);
  o.max_concurrency = 1000;
  RateLimiter limiter(o, &clock);
  std::vector<Event> charged;
  int64_t total = 0;
  for (int tick = 0; tick < 2000; ++tick) {
    // Estimate 150 tokens; the reply uses 60..149 (always within the estimate).
    absl::StatusOr<Permit> p = Try(limiter, clock, "s", 150);
    if (p.ok()) {
      const int64_t actual = 60 + (tick * 37) % 90;
      charged.push_back({clock.Now(), static_cast<double>(actual)});
      total += actual;
      limiter.Release(*p, AttemptResult::kSuccess, actual);
    }
    clock.Advance(absl::Milliseconds(50));
  }
  EXPECT_LE(MaxInWindow(charged, o.window), o.tpm);
  // Reconciliation frees what the estimate over-charged: well over the 6.67 calls/window
  // that estimates alone would allow.
  EXPECT_GT(static_cast<double>(charged.size()) / 10, 8.0);
  EXPECT_GT(total, 0);
}

TEST(Limiter, RequestBiggerThanTpmIsRefusedAtOnce) {
  ManualClock clock;
  LimiterOptions o;
  o.profile = "small";
  o.tpm = 100;
  RateLimiter limiter(o, &clock);
  absl::StatusOr<Permit> p = limiter.Acquire("s", 101, clock.Now() + absl::Hours(1));
  EXPECT_EQ(p.status().code(), absl::StatusCode::kResourceExhausted);
  EXPECT_NE(p.status().message().find("small"), std::string::npos);
}

TEST(Limiter, ConcurrencyHalvesOnceOn429AndRecoversAdditively) {
  ManualClock clock;
  LimiterOptions o;
  o.profile = "p";
  o.max_concurrency = 8;
  RateLimiter limiter(o, &clock);
  std::vector<Permit> permits;
  for (int i = 0; i < 8; ++i) permits.push_back(*Try(limiter, clock, "s", 1));
  EXPECT_FALSE(Try(limiter, clock, "s", 1).ok());
  // All eight see the same congestion: one halving, not eight.
  for (const Permit& p : permits) limiter.Release(p, AttemptResult::kRateLimited);
  EXPECT_EQ(limiter.Snapshot().concurrency_limit, 4);
  clock.Advance(absl::Seconds(1));
  // A call admitted after the decrease that is rate limited again halves again.
  Permit again = *Try(limiter, clock, "s", 1);
  limiter.Release(again, AttemptResult::kRateLimited);
  EXPECT_EQ(limiter.Snapshot().concurrency_limit, 2);
  // Additive increase: +1/limit per success, about one step per `limit` successes.
  for (int i = 0; i < 2; ++i) limiter.Release(*Try(limiter, clock, "s", 1), AttemptResult::kSuccess);
  EXPECT_EQ(limiter.Snapshot().concurrency_limit, 2);  // 2.9
  limiter.Release(*Try(limiter, clock, "s", 1), AttemptResult::kSuccess);
  EXPECT_EQ(limiter.Snapshot().concurrency_limit, 3);  // 3.24
  for (int i = 0; i < 200; ++i) {
    limiter.Release(*Try(limiter, clock, "s", 1), AttemptResult::kSuccess);
  }
  EXPECT_EQ(limiter.Snapshot().concurrency_limit, 8);  // Capped at max_concurrency.
}

TEST(Limiter, ServerErrorsDoNotHalveTheLimit) {
  ManualClock clock;
  LimiterOptions o;
  o.profile = "p";
  o.max_concurrency = 8;
  RateLimiter limiter(o, &clock);
  for (int i = 0; i < 2; ++i) {
    limiter.Release(*Try(limiter, clock, "s", 1), AttemptResult::kServerError);
  }
  EXPECT_EQ(limiter.Snapshot().concurrency_limit, 8);
  limiter.Release(*Try(limiter, clock, "s", 1), AttemptResult::kServerError);
  EXPECT_EQ(limiter.Snapshot().concurrency_limit, 7);  // Third in a row: minus one.
}

TEST(Limiter, PauseHoldsAllAdmissions) {
  ManualClock clock;
  LimiterOptions o;
  o.profile = "p";
  RateLimiter limiter(o, &clock);
  limiter.PauseUntil(clock.Now() + absl::Seconds(5));
  EXPECT_FALSE(Try(limiter, clock, "s", 1).ok());
  clock.Advance(absl::Seconds(5));
  EXPECT_TRUE(Try(limiter, clock, "s", 1).ok());
}

TEST(Limiter, GrantsRoundRobinAcrossSweeps) {
  LimiterOptions o;
  o.profile = "p";
  o.max_concurrency = 1;
  RateLimiter limiter(o, RealClock::Get());
  const absl::Time far = absl::Now() + absl::Seconds(30);
  Permit holder = *limiter.Acquire("warmup", 1, far);
  absl::Mutex mu;
  std::vector<std::string> order;
  std::vector<std::thread> threads;
  auto start = [&](const std::string& sweep) {
    threads.emplace_back([&, sweep] {
      Permit p = *limiter.Acquire(sweep, 1, far);
      {
        absl::MutexLock lock(&mu);
        order.push_back(sweep);
      }
      limiter.Release(p, AttemptResult::kSuccess);
    });
  };
  // Sweep "a" queues six calls before sweep "b" queues three.
  for (int i = 0; i < 6; ++i) {
    start("a");
    EXPECT_TRUE(WaitFor([&] { return limiter.Snapshot().queued >= i + 1; }, "the call to queue"));
  }
  for (int i = 0; i < 3; ++i) {
    start("b");
    EXPECT_TRUE(WaitFor([&] { return limiter.Snapshot().queued >= 7 + i; }, "the call to queue"));
  }
  limiter.Release(holder, AttemptResult::kSuccess);
  for (std::thread& t : threads) t.join();
  EXPECT_EQ(order, (std::vector<std::string>{"a", "b", "a", "b", "a", "b", "a", "a", "a"}));
}

TEST(Limiter, DeadlineWhileQueuedNamesTheProfile) {
  ManualClock clock;
  LimiterOptions o;
  o.profile = "slowpoke";
  o.max_concurrency = 1;
  RateLimiter limiter(o, &clock);
  Permit held = *Try(limiter, clock, "s", 1);
  absl::StatusOr<Permit> p = Try(limiter, clock, "s", 1);
  EXPECT_EQ(p.status().code(), absl::StatusCode::kDeadlineExceeded);
  EXPECT_NE(p.status().message().find("slowpoke"), std::string::npos);
  EXPECT_EQ(limiter.Snapshot().queued, 0);
  limiter.Release(held, AttemptResult::kSuccess);
}

TEST(Limiter, ShutdownCancelsWaiters) {
  LimiterOptions o;
  o.profile = "p";
  o.max_concurrency = 1;
  RateLimiter limiter(o, RealClock::Get());
  Permit held = *limiter.Acquire("s", 1, absl::InfiniteFuture());
  std::atomic<int> code{-1};
  std::thread waiter([&] {
    code = static_cast<int>(limiter.Acquire("s", 1, absl::InfiniteFuture()).status().code());
  });
  EXPECT_TRUE(WaitFor([&] { return limiter.Snapshot().queued > 0; }, "the waiter to queue"));
  limiter.Shutdown();
  waiter.join();
  EXPECT_EQ(code, static_cast<int>(absl::StatusCode::kCancelled));
  limiter.Release(held, AttemptResult::kSuccess);
}

}  // namespace
}  // namespace uavfarm::gateway

namespace uavfarm::gateway {
namespace {

TEST(Limiter, NeverSentCallsGiveTheirChargeBack) {
  ManualClock clock;
  LimiterOptions o;
  o.profile = "p";
  o.rpm = 1;
  o.tpm = 100;
  RateLimiter limiter(o, &clock);
  Permit p = *limiter.Acquire("s", 80, clock.Now());
  limiter.Release(p, AttemptResult::kOtherFailure, -1, clock.Now(), /*never_sent=*/true);
  Permit again = *limiter.Acquire("s", 80, clock.Now());  // Neither rpm nor tpm is used up.
  limiter.Release(again, AttemptResult::kOtherFailure);     // Sent (maybe): stays charged.
  EXPECT_FALSE(limiter.Acquire("s", 1, clock.Now()).ok());
}

TEST(Limiter, DoesNotAdmitACallWithTooLittleTimeLeft) {
  ManualClock clock;
  LimiterOptions o;
  o.profile = "p";
  o.max_concurrency = 1;
  RateLimiter limiter(o, &clock);
  Permit held = *limiter.Acquire("s", 1, clock.Now());
  absl::Status status;
  std::thread waiter([&] {
    status = limiter.Acquire("s", 1, clock.Now() + absl::Seconds(10), absl::Seconds(9)).status();
  });
  EXPECT_TRUE(WaitFor([&] { return limiter.Snapshot().queued > 0; }, "the waiter to queue"));
  clock.Advance(absl::Seconds(2));  // Only 8 s left: less than the 9 s the call needs.
  limiter.Release(held, AttemptResult::kSuccess);
  waiter.join();
  EXPECT_EQ(status.code(), absl::StatusCode::kDeadlineExceeded);
  EXPECT_NE(status.message().find("too little time left"), std::string::npos);
  EXPECT_EQ(limiter.Snapshot().in_flight, 0);
}

}  // namespace
}  // namespace uavfarm::gateway

namespace uavfarm::gateway {
namespace {

// Saturating demand (a try every 10 ms) for `duration`; returns the admission times.
std::vector<absl::Time> AdmitGreedily(RateLimiter& limiter, ManualClock& clock,
                                      absl::Duration duration) {
  std::vector<absl::Time> admitted;
  for (const absl::Time end = clock.Now() + duration; clock.Now() < end;
       clock.Advance(absl::Milliseconds(10))) {
    // A limiter that never turns a try away would admit forever: bounded, and a failure.
    for (int in_tick = 0;; ++in_tick) {
      if (in_tick == 100000) {
        ADD_FAILURE() << "the limiter admitted 100000 tries at " << clock.Now();
        return admitted;
      }
      absl::StatusOr<Permit> p = limiter.Acquire("s", 1, clock.Now());
      if (!p.ok()) break;
      admitted.push_back(clock.Now());
      limiter.Release(*p, AttemptResult::kSuccess, 1);
    }
  }
  return admitted;
}

std::vector<Event> Events(const std::vector<absl::Time>& times) {
  std::vector<Event> events;
  for (absl::Time t : times) events.push_back({t, 1});
  return events;
}

TEST(Limiter, SpreadsTheMinutesQuotaWithABoundedBurst) {
  ManualClock clock;
  LimiterOptions o;
  o.profile = "p";
  o.rpm = 600;
  o.window = absl::Seconds(60);
  o.max_concurrency = 1000;
  RateLimiter limiter(o, &clock);  // rpm_burst 0 = rpm / 10 = 60.
  const int burst = 60;
  const absl::Time start = clock.Now();
  const std::vector<absl::Time> admitted = AdmitGreedily(limiter, clock, absl::Minutes(3));
  const std::vector<Event> events = Events(admitted);
  // Any interval d holds at most the burst plus d's worth of requests spaced window / rpm
  // (100 ms) apart: at one instant the burst, in 10 s the burst plus 100. Any minute: rpm.
  EXPECT_LE(MaxInWindow(events, absl::Milliseconds(1)), burst);
  EXPECT_LE(MaxInWindow(events, absl::Seconds(1)), burst + 10);
  EXPECT_LE(MaxInWindow(events, absl::Seconds(10)), burst + 100);
  EXPECT_LE(MaxInWindow(events, o.window), o.rpm);
  // Beyond the first burst the spacing holds: the next 100 requests take 10 s.
  ASSERT_GT(admitted.size(), static_cast<size_t>(burst + 100));
  for (int i = 0; i < burst; ++i) EXPECT_EQ(admitted[i], start);
  for (int i = burst + 1; i < burst + 100; ++i) {
    EXPECT_EQ(admitted[i] - admitted[i - 1], absl::Milliseconds(100)) << i;
  }
  // Every 10 s of the first minute sends some of its quota (an instant full-window burst sent
  // 600 at once, and nothing for the rest of the minute).
  for (int w = 0; w < 6; ++w) {
    const absl::Time from = start + absl::Seconds(10 * w);
    const auto in_window = std::count_if(admitted.begin(), admitted.end(), [&](absl::Time t) {
      return t >= from && t < from + absl::Seconds(10);
    });
    EXPECT_GE(in_window, 40) << "window " << w;
    EXPECT_LE(in_window, burst + 100) << "window " << w;
  }
  // The quota is still used: about rpm per minute over three minutes.
  EXPECT_GE(admitted.size(), 0.95 * 3 * o.rpm);
}

TEST(Limiter, ExplicitBurstIsHonoured) {
  ManualClock clock;
  LimiterOptions o;
  o.profile = "p";
  o.rpm = 60;
  o.rpm_burst = 5;
  o.window = absl::Seconds(60);
  RateLimiter limiter(o, &clock);
  for (int i = 0; i < 5; ++i) {
    limiter.Release(*limiter.Acquire("s", 1, clock.Now()), AttemptResult::kSuccess, 1);
  }
  EXPECT_FALSE(limiter.Acquire("s", 1, clock.Now()).ok());  // Sixth: paced.
  clock.Advance(absl::Milliseconds(999));
  EXPECT_FALSE(limiter.Acquire("s", 1, clock.Now()).ok());
  clock.Advance(absl::Milliseconds(1));  // window / rpm = 1 s after the burst.
  EXPECT_TRUE(limiter.Acquire("s", 1, clock.Now()).ok());
}

TEST(Limiter, FullQueueRefusesAtOnceWithRetryAfter) {
  ManualClock clock;
  LimiterOptions o;
  o.profile = "busy";
  o.max_concurrency = 1;
  o.max_queued = 2;
  RateLimiter limiter(o, &clock);
  Permit held = *limiter.Acquire("s", 1, clock.Now());
  std::vector<std::thread> waiters;
  std::atomic<int> cancelled_codes{0};
  for (int i = 0; i < 2; ++i) {
    waiters.emplace_back([&] {
      absl::Status s = limiter.Acquire("s", 1, absl::InfiniteFuture()).status();
      if (s.code() == absl::StatusCode::kCancelled) ++cancelled_codes;
    });
  }
  EXPECT_TRUE(WaitFor([&] { return limiter.Snapshot().queued >= 2; }, "both waiters to queue"));
  absl::StatusOr<Permit> refused = limiter.Acquire("s", 1, absl::InfiniteFuture());
  EXPECT_EQ(refused.status().code(), absl::StatusCode::kResourceExhausted);
  EXPECT_TRUE(IsAdmissionQueueFull(refused.status()));
  EXPECT_NE(refused.status().message().find("busy"), std::string::npos);
  std::optional<absl::Duration> retry_after = RetryAfterOf(refused.status());
  ASSERT_TRUE(retry_after.has_value());
  EXPECT_GE(*retry_after, absl::Seconds(1));
  EXPECT_EQ(limiter.Snapshot().queue_full_total, 1);
  // A retry of an admitted call is not turned away by the full queue: it waits (here until
  // its deadline, which is now).
  AcquireOptions retry;
  retry.retry = true;
  EXPECT_EQ(limiter.Acquire("s", 1, clock.Now(), retry).status().code(),
            absl::StatusCode::kDeadlineExceeded);
  // A request too big for tpm is not a full queue.
  EXPECT_FALSE(IsAdmissionQueueFull(absl::ResourceExhaustedError("x")));
  limiter.Shutdown();
  for (std::thread& t : waiters) t.join();
  EXPECT_EQ(cancelled_codes, 2);
  limiter.Release(held, AttemptResult::kSuccess);
}

TEST(Limiter, CallerThatGoesAwayLeavesTheQueueUnsent) {
  ManualClock clock;
  LimiterOptions o;
  o.profile = "p";
  o.max_concurrency = 1;
  RateLimiter limiter(o, &clock);
  Permit held = *limiter.Acquire("s", 1, clock.Now());
  std::atomic<bool> gone{false};
  absl::Status status;
  std::thread waiter([&] {
    AcquireOptions a;
    a.cancelled = [&gone] { return gone.load(); };
    status = limiter.Acquire("s", 1, absl::InfiniteFuture(), a).status();
  });
  EXPECT_TRUE(WaitFor([&] { return limiter.Snapshot().queued > 0; }, "the waiter to queue"));
  gone = true;
  waiter.join();
  EXPECT_EQ(status.code(), absl::StatusCode::kCancelled);
  EXPECT_EQ(limiter.Snapshot().queued, 0);
  EXPECT_EQ(limiter.Snapshot().cancelled_total, 1);
  limiter.Release(held, AttemptResult::kSuccess);
  EXPECT_EQ(limiter.Snapshot().in_flight, 0);  // Nobody was admitted in its place.
  EXPECT_EQ(limiter.Snapshot().sent_total, 1);  // Only the held call.
}

TEST(Limiter, TransportResendsAreChargedToTheWindow) {
  ManualClock clock;
  LimiterOptions o;
  o.profile = "p";
  o.rpm = 3;
  o.rpm_burst = 3;
  RateLimiter limiter(o, &clock);
  Permit p = *limiter.Acquire("s", 1, clock.Now());
  // libcurl sent the request twice more on fresh connections: three requests in the window.
  limiter.Release(p, AttemptResult::kSuccess, 1, clock.Now(), false, /*extra_sends=*/2);
  EXPECT_EQ(limiter.Snapshot().window_requests, 3);
  EXPECT_EQ(limiter.Snapshot().sent_total, 3);
  EXPECT_FALSE(limiter.Acquire("s", 1, clock.Now()).ok());
  clock.Advance(o.window);
  EXPECT_TRUE(limiter.Acquire("s", 1, clock.Now()).ok());
}

TEST(Limiter, ResendIsAdmittedOnlyIfTheWindowHasRoom) {
  ManualClock clock;
  LimiterOptions o;
  o.profile = "p";
  o.rpm = 3;
  o.rpm_burst = 3;
  RateLimiter limiter(o, &clock);
  Permit p = *limiter.Acquire("s", 1, clock.Now());
  EXPECT_TRUE(limiter.ChargeResend(p));   // Two requests in the window.
  Permit q = *limiter.Acquire("s", 1, clock.Now());  // Three.
  EXPECT_FALSE(limiter.ChargeResend(q));  // A fourth would exceed rpm: not sent.
  limiter.Release(p, AttemptResult::kSuccess, 1);
  limiter.Release(q, AttemptResult::kOtherFailure);
  EXPECT_EQ(limiter.Snapshot().window_requests, 3);
  EXPECT_EQ(limiter.Snapshot().sent_total, 3);
}

}  // namespace
}  // namespace uavfarm::gateway
