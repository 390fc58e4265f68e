#include "sim_worker/episode/cpu_slots.h"

#include <algorithm>
#include <atomic>
#include <memory>
#include <thread>
#include <vector>

#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "gtest/gtest.h"
#include "tests/common/wait.h"

namespace uavfarm::episode {
namespace {

TEST(CpuSlotsTest, NoMoreThreadsComputeThanThereAreSlots) {
  CpuSlots slots(2);
  std::atomic<int> computing{0}, peak{0};
  std::vector<std::thread> threads;
  for (int i = 0; i < 8; ++i) {
    threads.emplace_back([&] {
      CpuSlots::Hold hold(&slots);
      const int now = ++computing;
      int seen = peak.load();
      while (now > seen && !peak.compare_exchange_weak(seen, now)) {
      }
      absl::SleepFor(absl::Milliseconds(20));
      --computing;
    });
  }
  for (std::thread& t : threads) t.join();
  EXPECT_EQ(peak.load(), 2);
  EXPECT_TRUE(slots.HasRoom());
}

TEST(CpuSlotsTest, AYieldingThreadLetsAnotherCompute) {
  CpuSlots slots(1);
  std::atomic<bool> other_ran{false};
  CpuSlots::Hold hold(&slots);
  std::thread other([&] {
    CpuSlots::Hold inner(&slots);
    other_ran = true;
  });
  {
    // While this thread waits (as on the LLM), the other one gets the only slot.
    CpuSlots::Yield waiting;
    other.join();
  }
  EXPECT_TRUE(other_ran);
  // The slot is taken back after the wait: a third thread has to wait for it.
  std::atomic<bool> third_ran{false};
  std::thread third([&] {
    CpuSlots::Hold h(&slots);
    third_ran = true;
  });
  EXPECT_TRUE(WaitFor([&] { return slots.waiting() > 0; }, "a holder to wait for a slot"));
  EXPECT_FALSE(third_ran);
  {
    CpuSlots::Yield waiting;
    third.join();
  }
  EXPECT_TRUE(third_ran);
}

TEST(CpuSlotsTest, RoomIsTheAverageUseOfTheSlotsNotTheMoment) {
  CpuSlots slots(1);
  {
    // A burst: the only slot is taken and someone waits, but only for a moment.
    CpuSlots::Hold hold(&slots);
    std::thread waiter([&] { CpuSlots::Hold h(&slots); });
    EXPECT_TRUE(WaitFor([&] { return slots.waiting() > 0; }, "a holder to wait for a slot"));
    EXPECT_TRUE(slots.HasRoom());
    absl::SleepFor(absl::Seconds(3));  // Held for three time constants: busy ~95 %.
    EXPECT_FALSE(slots.HasRoom());
    CpuSlots::Yield let_the_waiter_in;
    waiter.join();
  }
  absl::SleepFor(absl::Seconds(3));  // Idle for as long: busy ~5 %.
  EXPECT_TRUE(slots.HasRoom());
}

TEST(CpuSlotsTest, YieldWithoutASlotAndHoldOfNoSlotsDoNothing) {
  CpuSlots slots(1);
  {
    CpuSlots::Yield nothing_held;  // e.g. eval-accuracy's calls, outside any episode.
    EXPECT_TRUE(slots.HasRoom());
  }
  CpuSlots::Hold unlimited(nullptr);
  EXPECT_TRUE(slots.HasRoom());
}

TEST(CpuSlotsTest, ZeroMeansOnePerCore) {
  EXPECT_EQ(CpuSlots(0).slots(),
            std::max(1, static_cast<int>(std::thread::hardware_concurrency())));
  EXPECT_EQ(CpuSlots(3).slots(), 3);
}

TEST(CpuSlotsTest, WaitersAreCounted) {
  CpuSlots slots(1);
  auto hold = std::make_unique<CpuSlots::Hold>(&slots);
  std::thread waiter([&] { CpuSlots::Hold h(&slots); });
  EXPECT_TRUE(WaitFor([&] { return slots.waiting() > 0; }, "a holder to wait for a slot"));
  EXPECT_EQ(slots.waiting(), 1);
  hold.reset();
  waiter.join();
  EXPECT_EQ(slots.waiting(), 0);
}

}  // namespace
}  // namespace uavfarm::episode
