#include "sim_worker/episode/cpu_slots.h"

#include <algorithm>
#include <cmath>
#include <thread>

#include "absl/time/clock.h"

namespace uavfarm::episode {
namespace {

// The slots the current thread holds, or null (none held, or given back by a Yield).
thread_local CpuSlots* held = nullptr;

int SlotsFor(int requested) {
  if (requested > 0) return requested;
  return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

bool SlotFree(int* free) { return *free > 0; }

}  // namespace

CpuSlots::CpuSlots(int slots)
    : slots_(SlotsFor(slots)), free_(slots_), averaged_at_(absl::Now()) {}

void CpuSlots::Average() {
  // Time constant of the average: long enough to smooth a burst of returning calls, short
  // enough to notice within a second or two that the cores filled up.
  constexpr double kTauS = 1.0;
  const absl::Time now = absl::Now();
  const double dt = std::max(0.0, absl::ToDoubleSeconds(now - averaged_at_));
  const double keep = std::exp(-dt / kTauS);
  busy_ = busy_ * keep + (1 - keep) * static_cast<double>(slots_ - free_) / slots_;
  averaged_at_ = now;
}

bool CpuSlots::HasRoom() {
  absl::MutexLock lock(&mu_);
  Average();
  return busy_ < kBusy;
}

int CpuSlots::waiting() {
  absl::MutexLock lock(&mu_);
  return waiting_;
}

void CpuSlots::Acquire() {
  absl::MutexLock lock(&mu_);
  ++waiting_;
  mu_.Await(absl::Condition(&SlotFree, &free_));
  --waiting_;
  Average();
  --free_;
}

void CpuSlots::Release() {
  absl::MutexLock lock(&mu_);
  Average();
  ++free_;
}

CpuSlots::Hold::Hold(CpuSlots* slots) : slots_(slots), previous_(held) {
  if (slots_ == nullptr) return;
  slots_->Acquire();
  held = slots_;
}

CpuSlots::Hold::~Hold() {
  if (slots_ == nullptr) return;
  slots_->Release();
  held = previous_;
}

CpuSlots::Yield::Yield() : slots_(held) {
  if (slots_ == nullptr) return;
  slots_->Release();
  held = nullptr;
}

CpuSlots::Yield::~Yield() {
  if (slots_ == nullptr) return;
  slots_->Acquire();
  held = slots_;
}

}  // namespace uavfarm::episode
