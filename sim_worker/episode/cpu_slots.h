// CpuSlots: how many episode threads may compute at once — one slot per core by default.
//
// A worker keeps many more episodes in flight than it has cores, because an episode spends most
// of its life waiting for the LLM. An episode thread holds a slot while it computes (flights,
// interpretation, observation, scoring) and gives it up while it waits on the gateway, so the
// cores stay busy with whichever episodes have work and a waiting episode costs no CPU. Unlike
// handing the CPU work to a separate pool, the thread that waited keeps its own stack and
// caches: a hand-off per LLM call would cost two thread wake-ups (docs/performance.md).
//
// Usage: a CpuSlots::Hold for the life of an episode; LlmClient::Complete releases the calling
// thread's slot for the duration of the call with a CpuSlots::Yield (a no-op for a thread that
// holds none, e.g. `uavfarm eval-accuracy`). Thread-safe.
#ifndef UAVFARM_SIM_WORKER_EPISODE_CPU_SLOTS_H_
#define UAVFARM_SIM_WORKER_EPISODE_CPU_SLOTS_H_

#include "absl/base/thread_annotations.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/time.h"

namespace uavfarm::episode {

class CpuSlots {
 public:
  // `slots` <= 0 means one per core.
  explicit CpuSlots(int slots);
  CpuSlots(const CpuSlots&) = delete;
  CpuSlots& operator=(const CpuSlots&) = delete;

  int slots() const { return slots_; }

  // True while the slots were held less than kBusy of the time over about the last second (an
  // exponentially weighted average): the cores have room for more work. An average, not the
  // moment, because episodes waiting on one model come back in bursts: a burst that briefly
  // queues for the slots says nothing about how busy the cores are.
  bool HasRoom();
  static constexpr double kBusy = 0.9;
  // Threads waiting for a slot now.
  int waiting();

  // Holds a slot of `slots` for its lifetime (blocking until one is free); `slots` may be null
  // (no limit). Marks the thread, so a Yield inside it releases this slot. Holds of the same
  // slots must not nest on one thread (the inner one would wait for the outer one's slot).
  class Hold {
   public:
    explicit Hold(CpuSlots* slots);
    ~Hold();
    Hold(const Hold&) = delete;
    Hold& operator=(const Hold&) = delete;

   private:
    CpuSlots* const slots_;
    CpuSlots* const previous_;  // The thread's mark before this Hold.
  };

  // Gives the calling thread's slot back for its lifetime and takes one again at the end.
  class Yield {
   public:
    Yield();
    ~Yield();
    Yield(const Yield&) = delete;
    Yield& operator=(const Yield&) = delete;

   private:
    CpuSlots* const slots_;  // Null when the thread held no slot.
  };

 private:
  void Acquire();
  void Release();

  // Brings the average share of held slots up to now (call before free_ changes).
  void Average() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);

  const int slots_;
  absl::Mutex mu_;
  int free_ ABSL_GUARDED_BY(mu_);
  int waiting_ ABSL_GUARDED_BY(mu_) = 0;
  double busy_ ABSL_GUARDED_BY(mu_) = 0;  // Average share of slots held.
  absl::Time averaged_at_ ABSL_GUARDED_BY(mu_);
};

}  // namespace uavfarm::episode

#endif  // UAVFARM_SIM_WORKER_EPISODE_CPU_SLOTS_H_
