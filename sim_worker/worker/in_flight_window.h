// InFlightWindow: how many episodes a worker keeps in flight, sized by what the LLM gateway
// admits rather than by the cores.
//
// An episode spends most of its life waiting for the LLM, so the number that saturates a
// profile is roughly its admitted calls in flight (max_concurrency, the AIMD window, or
// rpm × latency) — not knowable up front, and it moves. The window therefore starts at the
// CPU slots and grows by kGrowthPerCall for every LLM call that the gateway admitted at once
// (CompleteResponse.queued_s below kQueuedS) while the cores had room and no profile of this
// worker was queueing; a queued call marks its profile saturated until one of its calls is
// admitted at once again. So growth stops where the gateway starts to hold calls back, and
// with a CPU-bound (synthetic) model it stays near the cores. Growing by two per call triples
// the window per round trip (TCP's slow start doubles): a rate window that is not filled in
// the first minute is lost for good, and overshooting costs only waiting episodes. It never
// shrinks: an
// episode waiting in the gateway's queue costs a thread and its state, no CPU, and keeping
// the queue non-empty is what keeps a rate-limited profile at its limit. `max` bounds it.
// Thread-safe.
#ifndef UAVFARM_SIM_WORKER_WORKER_IN_FLIGHT_WINDOW_H_
#define UAVFARM_SIM_WORKER_WORKER_IN_FLIGHT_WINDOW_H_

#include <functional>
#include <memory>
#include <set>
#include <string>

#include "absl/base/thread_annotations.h"
#include "absl/synchronization/mutex.h"
#include "sim_worker/episode/cpu_slots.h"
#include "uavfarm/v1/llm.pb.h"

namespace uavfarm::worker {

class InFlightWindow {
 public:
  // The default bound: 1 000 idle episodes in flight fit well within 1 GiB
  // (docs/performance.md).
  static constexpr int kDefaultMax = 1024;

  // A call that waited at least this long for the gateway's limiter was held back.
  static constexpr double kQueuedS = 0.01;
  // Episodes added for each call admitted at once while there is room.
  static constexpr int kGrowthPerCall = 2;

  InFlightWindow(int initial, int max);

  int target();
  int max() const { return max_; }

  // One successful LLM call of `profile` that waited `queued_s` for admission; `cpu_has_room`
  // says whether a CPU slot was free with nobody waiting for one.
  void OnLlmCall(const std::string& profile, double queued_s, bool cpu_has_room);

 private:
  const int max_;
  absl::Mutex mu_;
  int target_ ABSL_GUARDED_BY(mu_);
  std::set<std::string> saturated_ ABSL_GUARDED_BY(mu_);
};

// An LlmClientOptions::on_response that feeds `window`, asking `cpu` whether the cores have
// room.
std::function<void(const v1::CompleteRequest&, const v1::CompleteResponse&)> WindowObserver(
    std::shared_ptr<InFlightWindow> window, std::shared_ptr<episode::CpuSlots> cpu);

}  // namespace uavfarm::worker

#endif  // UAVFARM_SIM_WORKER_WORKER_IN_FLIGHT_WINDOW_H_
