#include "sim_worker/worker/in_flight_window.h"

#include <algorithm>

namespace uavfarm::worker {

InFlightWindow::InFlightWindow(int initial, int max)
    : max_(std::max(1, max)), target_(std::clamp(initial, 1, max_)) {}

int InFlightWindow::target() {
  absl::MutexLock lock(&mu_);
  return target_;
}

void InFlightWindow::OnLlmCall(const std::string& profile, double queued_s, bool cpu_has_room) {
  absl::MutexLock lock(&mu_);
  if (queued_s >= kQueuedS) {
    saturated_.insert(profile);
    return;
  }
  saturated_.erase(profile);
  if (cpu_has_room && saturated_.empty()) target_ = std::min(max_, target_ + kGrowthPerCall);
}

std::function<void(const v1::CompleteRequest&, const v1::CompleteResponse&)> WindowObserver(
    std::shared_ptr<InFlightWindow> window, std::shared_ptr<episode::CpuSlots> cpu) {
  return [window = std::move(window), cpu = std::move(cpu)](const v1::CompleteRequest& request,
                                                           const v1::CompleteResponse& response) {
    window->OnLlmCall(request.profile(), response.queued_s(), cpu->HasRoom());
  };
}

}  // namespace uavfarm::worker
