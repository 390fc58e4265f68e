#include "llm_gateway/elastic_task_queue.h"

#include <atomic>
#include <vector>

#include "absl/synchronization/mutex.h"
#include "absl/synchronization/notification.h"
#include "absl/time/clock.h"
#include "gtest/gtest.h"
#include "tests/common/wait.h"

namespace uavfarm::gateway {
namespace {

TEST(ElasticTaskQueue, EveryTaskStartsWhileTheOthersStillRun) {
  ElasticTaskQueueOptions o;
  o.min_threads = 2;  // Far fewer than the tasks: the queue grows instead of making them wait.
  ElasticTaskQueue queue(o);
  absl::Notification release;
  std::atomic<int> started{0};
  std::atomic<int> finished{0};
  for (int i = 0; i < 200; ++i) {
    queue.enqueue([&] {
      ++started;
      release.WaitForNotification();
      ++finished;
    });
  }
  EXPECT_TRUE(WaitFor([&] { return started == 200; }, "200 tasks to start"));
  EXPECT_EQ(finished, 0);  // All 200 run at once: none waited for another to end.
  EXPECT_EQ(queue.waiting(), 0);
  release.Notify();
  queue.shutdown();
  EXPECT_EQ(finished, 200);
  EXPECT_EQ(queue.threads(), 0);
}

TEST(ElasticTaskQueue, TasksBeyondTheCapWaitAndRunInOrder) {
  ElasticTaskQueueOptions o;
  o.min_threads = 1;
  o.max_threads = 2;
  ElasticTaskQueue queue(o);
  absl::Notification release;
  std::atomic<int> started{0};
  absl::Mutex mu;
  std::vector<int> order;
  for (int i = 0; i < 4; ++i) {
    queue.enqueue([&, i] {
      {
        absl::MutexLock lock(&mu);
        order.push_back(i);  // Start order.
      }
      ++started;
      release.WaitForNotification();
    });
  }
  EXPECT_TRUE(WaitFor([&] { return started == 2; }, "2 tasks to start"));
  EXPECT_EQ(queue.threads(), 2);
  EXPECT_EQ(queue.waiting(), 2);
  release.Notify();
  queue.shutdown();  // Runs what was queued before it joins.
  EXPECT_EQ(started, 4);
  ASSERT_EQ(order.size(), 4u);
  // The two queued tasks started after the first two, in the order they were queued.
  EXPECT_EQ(order[2], 2);
  EXPECT_EQ(order[3], 3);
}

TEST(ElasticTaskQueue, IdleThreadsAboveTheMinimumExit) {
  ElasticTaskQueueOptions o;
  o.min_threads = 3;
  o.idle_exit = absl::Milliseconds(20);
  ElasticTaskQueue queue(o);
  absl::Notification release;
  std::atomic<int> started{0};
  for (int i = 0; i < 10; ++i) {
    queue.enqueue([&] {
      ++started;
      release.WaitForNotification();
    });
  }
  EXPECT_TRUE(WaitFor([&] { return started == 10; }, "10 tasks to start"));
  EXPECT_EQ(queue.threads(), 10);
  release.Notify();
  EXPECT_TRUE(WaitFor([&] { return queue.threads() == 3; }, "the idle threads to exit down to 3"));
  // The ones kept still serve.
  std::atomic<bool> ran{false};
  queue.enqueue([&] { ran = true; });
  EXPECT_TRUE(WaitFor([&] { return ran.load(); }, "the task to run"));
  EXPECT_LE(queue.threads(), 4);
  queue.shutdown();
}

}  // namespace
}  // namespace uavfarm::gateway
