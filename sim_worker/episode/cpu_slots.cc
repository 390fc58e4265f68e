#include "sim_worker/episode/cpu_slots.h"

#include <algorithm>
#include <thread>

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

CpuSlots::CpuSlots(int slots) : slots_(SlotsFor(slots)), free_(slots_) {}

bool CpuSlots::HasRoom() {
  absl::MutexLock lock(&mu_);
  return free_ > 0 && waiting_ == 0;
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
  --free_;
}

void CpuSlots::Release() {
  absl::MutexLock lock(&mu_);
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
