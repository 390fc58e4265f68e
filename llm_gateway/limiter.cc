#include "llm_gateway/limiter.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "absl/strings/cord.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "llm_gateway/retry.h"

namespace uavfarm::gateway {
namespace {

constexpr char kQueueFullPayload[] = "type.uavfarm.dev/gateway.admission_queue_full";
// How often a waiting call asks whether its caller is still there.
constexpr absl::Duration kCancelPoll = absl::Milliseconds(100);

int Burst(const LimiterOptions& o) {
  if (o.rpm_burst > 0) return o.rpm_burst;
  return std::max(1, static_cast<int>(std::floor(o.rpm / 10)));
}

absl::Duration Spacing(const LimiterOptions& o) {
  return o.rpm > 0 ? o.window / o.rpm : absl::ZeroDuration();
}

}  // namespace

bool IsAdmissionQueueFull(const absl::Status& status) {
  return status.code() == absl::StatusCode::kResourceExhausted &&
         status.GetPayload(kQueueFullPayload).has_value();
}

RateLimiter::RateLimiter(LimiterOptions options, Clock* clock)
    : options_(std::move(options)),
      clock_(clock),
      spacing_(Spacing(options_)),
      tolerance_(spacing_ * (Burst(options_) - 1)) {
  absl::MutexLock lock(&mu_);
  concurrency_limit_ = std::max(1, options_.max_concurrency);
}

int RateLimiter::CurrentLimit() const {
  return std::max(1, static_cast<int>(std::floor(concurrency_limit_)));
}

void RateLimiter::Prune(absl::Time now) {
  // A released request sent at time t occupies the half-open window [t, t + window).
  // Entries are few (at most rpm plus those in flight), so a scan is cheap.
  auto expired = [&](const Admission& a) { return a.released && a.at + options_.window <= now; };
  int64_t expired_tokens = 0;
  auto keep = std::remove_if(window_.begin(), window_.end(), [&](const Admission& a) {
    if (!expired(a)) return false;
    expired_tokens += a.tokens;
    return true;
  });
  window_.erase(keep, window_.end());
  window_tokens_ -= expired_tokens;
}

absl::Time RateLimiter::PacedFrom() const {
  if (spacing_ == absl::ZeroDuration() || paced_at_ == absl::InfinitePast()) return absl::InfinitePast();
  return paced_at_ - tolerance_;
}

bool RateLimiter::CanAdmit(int64_t tokens, absl::Time now) {
  if (now < paused_until_) return false;
  if (now < PacedFrom()) return false;
  if (in_flight_ >= CurrentLimit()) return false;
  Prune(now);
  if (options_.rpm > 0 && static_cast<double>(window_.size()) + 1 > options_.rpm) return false;
  if (options_.tpm > 0 && static_cast<double>(window_tokens_ + tokens) > options_.tpm) {
    return false;
  }
  return true;
}

std::deque<RateLimiter::Waiter*>* RateLimiter::NextQueue() {
  if (queued_ == 0) return nullptr;
  // Round robin: the first non-empty sweep queue after the one served last, wrapping.
  auto it = queues_.upper_bound(last_served_);
  for (size_t i = 0; i < queues_.size(); ++i, ++it) {
    if (it == queues_.end()) it = queues_.begin();
    if (!it->second.empty()) return &it->second;
  }
  return nullptr;
}

void RateLimiter::Dispatch(absl::Time now) {
  bool granted_any = false;
  while (std::deque<Waiter*>* queue = NextQueue()) {
    Waiter* w = queue->front();
    if (now > w->last_useful_start) {
      // Too late to be worth sending: drop it instead of letting it block the round robin.
      queue->pop_front();
      --queued_;
      w->expired = true;
      if (queue->empty()) queues_.erase(w->sweep);
      granted_any = true;
      continue;
    }
    if (!CanAdmit(w->tokens, now)) break;  // Head of the round robin waits; no overtaking.
    queue->pop_front();
    --queued_;
    if (queue->empty()) queues_.erase(w->sweep);
    const uint64_t id = next_id_++;
    window_.push_back({id, now, w->tokens, false});
    window_tokens_ += w->tokens;
    if (spacing_ > absl::ZeroDuration()) paced_at_ = std::max(paced_at_, now) + spacing_;
    ++in_flight_;
    w->granted = true;
    w->permit = Permit{id, now, w->sweep};
    last_served_ = w->sweep;
    granted_any = true;
  }
  if (granted_any) changed_.SignalAll();
}

absl::Time RateLimiter::NextChange(absl::Time now) {
  absl::Time next = absl::InfiniteFuture();
  if (now < paused_until_) next = paused_until_;
  if (now < PacedFrom()) next = std::min(next, PacedFrom());
  for (const Admission& a : window_) {
    if (a.released) next = std::min(next, a.at + options_.window);
  }
  return std::max(next, now);
}

absl::Duration RateLimiter::DrainEstimate(absl::Time now) {
  // Each waiting call needs a pacing slot (with rpm) and a share of the concurrency limit
  // for about one call's length; the slower of the two sets the pace.
  absl::Duration per_call = mean_call_ / CurrentLimit();
  per_call = std::max(per_call, spacing_);
  absl::Duration wait = per_call * std::max(1, queued_);
  if (now < paused_until_) wait += paused_until_ - now;
  return std::clamp(wait, absl::Seconds(1), std::max(absl::Seconds(1), options_.window * 10));
}

void RateLimiter::Ungrant(const Permit& permit) {
  --in_flight_;
  for (auto it = window_.rbegin(); it != window_.rend(); ++it) {
    if (it->id != permit.id) continue;
    window_tokens_ -= it->tokens;
    window_.erase(std::next(it).base());
    break;
  }
  if (spacing_ > absl::ZeroDuration() && paced_at_ != absl::InfinitePast()) {
    paced_at_ -= spacing_;
  }
}

absl::StatusOr<Permit> RateLimiter::Acquire(const std::string& sweep, int64_t estimated_tokens,
                                            absl::Time deadline, const AcquireOptions& options) {
  if (options_.tpm > 0 && static_cast<double>(estimated_tokens) > options_.tpm) {
    return absl::ResourceExhaustedError(absl::StrCat(
        "profile '", options_.profile, "': the request is estimated at ", estimated_tokens,
        " tokens, more than the profile's limit of ", options_.tpm,
        " tokens per window; lower max_tokens or shorten the prompt"));
  }
  absl::MutexLock lock(&mu_);
  if (shutdown_) return absl::CancelledError("gateway is shutting down");
  if (options_.max_queued > 0 && queued_ >= options_.max_queued && !options.retry) {
    // Shedding load at the door keeps the queue's wait bounded, instead of holding the
    // connections of callers whose deadlines will pass before their turn.
    ++queue_full_total_;
    const absl::Duration retry_after = DrainEstimate(clock_->Now());
    absl::Status full = absl::ResourceExhaustedError(absl::StrFormat(
        "profile '%s': overloaded, %d calls are already waiting for the rate limiter (the "
        "profile's max_queued) and %d are in flight; retry in about %.0f s",
        options_.profile, queued_, in_flight_, std::ceil(absl::ToDoubleSeconds(retry_after))));
    full.SetPayload(kQueueFullPayload, absl::Cord("1"));
    SetRetryAfter(&full, retry_after);
    return full;
  }
  Waiter waiter;
  waiter.sweep = sweep;
  waiter.tokens = estimated_tokens;
  waiter.last_useful_start = deadline - options.min_time_left;
  queues_[sweep].push_back(&waiter);
  ++queued_;
  const absl::Time enqueued = clock_->Now();
  bool gone = false;
  while (true) {
    const absl::Time now = clock_->Now();
    Dispatch(now);
    if (waiter.granted) return waiter.permit;
    if (waiter.expired || shutdown_ || now >= deadline) break;
    const absl::Time wake = std::min(deadline, NextChange(now));
    // Wake for grants and releases (signalled) or when the window or pause moves on.
    absl::Duration wait = clock_->MaxBlockingWait(
        wake == absl::InfiniteFuture() ? absl::Seconds(1) : std::max(wake - now, absl::ZeroDuration()));
    if (options.cancelled) wait = std::min(wait, kCancelPoll);
    changed_.WaitWithTimeout(&mu_, std::max(wait, absl::Microseconds(50)));
    if (options.cancelled) {
      // The predicate may make a system call: ask it without holding up the other waiters.
      mu_.Unlock();
      gone = options.cancelled();
      mu_.Lock();
      if (gone) {
        if (waiter.granted) Ungrant(waiter.permit);
        break;
      }
    }
  }
  if (!waiter.expired && !waiter.granted) {
    std::deque<Waiter*>& queue = queues_[sweep];
    queue.erase(std::find(queue.begin(), queue.end(), &waiter));
    --queued_;
    if (queue.empty()) queues_.erase(sweep);
  }
  if (gone) {
    ++cancelled_total_;
    Dispatch(clock_->Now());  // Its grant, if any, goes to the next in line.
    return absl::CancelledError(absl::StrCat(
        "profile '", options_.profile, "': the caller went away after waiting ",
        absl::FormatDuration(clock_->Now() - enqueued), " for the rate limiter; not sent"));
  }
  if (shutdown_) return absl::CancelledError("gateway is shutting down");
  return absl::DeadlineExceededError(absl::StrCat(
      "profile '", options_.profile, "': ", waiter.expired ? "too little time left to send after waiting " : "deadline passed after waiting ",
      absl::FormatDuration(clock_->Now() - enqueued), " for the rate limiter (", queued_,
      " other calls waiting, ", in_flight_, " in flight)"));
}

void RateLimiter::Release(const Permit& permit, AttemptResult result, int64_t actual_tokens,
                          absl::Time sent_at, bool never_sent, int extra_sends) {
  absl::MutexLock lock(&mu_);
  --in_flight_;
  const absl::Time now = clock_->Now();
  for (auto it = window_.rbegin(); it != window_.rend(); ++it) {
    if (it->id != permit.id) continue;
    if (never_sent) {
      window_tokens_ -= it->tokens;
      window_.erase(std::next(it).base());
      break;
    }
    it->released = true;
    it->at = std::min(now, std::max(it->at, sent_at));
    if (actual_tokens >= 0) {
      window_tokens_ += actual_tokens - it->tokens;
      it->tokens = actual_tokens;
    }
    break;
  }
  if (never_sent) {
    if (spacing_ > absl::ZeroDuration() && paced_at_ != absl::InfinitePast()) {
      paced_at_ -= spacing_;
    }
  } else {
    sent_total_ += 1 + std::max(0, extra_sends);
    // The provider saw the re-sends; charging them late (from now) errs on the safe side.
    for (int i = 0; i < extra_sends; ++i) {
      window_.push_back({next_id_++, now, 0, true});
      if (spacing_ > absl::ZeroDuration()) paced_at_ = std::max(paced_at_, now) + spacing_;
    }
  }
  if (result != AttemptResult::kCancelled) {
    mean_call_ = mean_call_ * 0.8 + (now - permit.admitted) * 0.2;
  }
  const double max = std::max(1, options_.max_concurrency);
  switch (result) {
    case AttemptResult::kSuccess:
      consecutive_server_errors_ = 0;
      concurrency_limit_ = std::min(max, concurrency_limit_ + 1.0 / concurrency_limit_);
      break;
    case AttemptResult::kRateLimited:
      // One decrease per congestion event: calls admitted before the last decrease were
      // sent under the old limit and report the same congestion.
      if (permit.admitted > last_decrease_) {
        concurrency_limit_ = std::max(1.0, std::floor(concurrency_limit_ / 2));
        last_decrease_ = clock_->Now();
      }
      break;
    case AttemptResult::kServerError:
      if (++consecutive_server_errors_ >= 3) {
        concurrency_limit_ = std::max(1.0, concurrency_limit_ - 1);
        consecutive_server_errors_ = 0;
      }
      break;
    case AttemptResult::kCancelled:
      ++cancelled_total_;
      break;
    case AttemptResult::kOtherFailure:
      break;
  }
  Dispatch(clock_->Now());
  changed_.SignalAll();
}

bool RateLimiter::ChargeResend(const Permit& permit) {
  absl::MutexLock lock(&mu_);
  const absl::Time now = clock_->Now();
  if (now < paused_until_ || now < PacedFrom()) return false;
  Prune(now);
  if (options_.rpm > 0 && static_cast<double>(window_.size()) + 1 > options_.rpm) return false;
  // Charged as sent now; no tokens: the call's estimate already covers the one reply.
  window_.push_back({next_id_++, now, 0, true});
  if (spacing_ > absl::ZeroDuration()) paced_at_ = std::max(paced_at_, now) + spacing_;
  ++sent_total_;
  (void)permit;
  return true;
}

void RateLimiter::PauseUntil(absl::Time until) {
  absl::MutexLock lock(&mu_);
  paused_until_ = std::max(paused_until_, until);
}

void RateLimiter::Shutdown() {
  absl::MutexLock lock(&mu_);
  shutdown_ = true;
  changed_.SignalAll();
}

LimiterSnapshot RateLimiter::Snapshot() {
  absl::MutexLock lock(&mu_);
  Prune(clock_->Now());
  LimiterSnapshot s;
  s.in_flight = in_flight_;
  s.queued = queued_;
  s.concurrency_limit = CurrentLimit();
  s.window_requests = static_cast<int>(window_.size());
  s.window_tokens = window_tokens_;
  s.sent_total = sent_total_;
  s.queue_full_total = queue_full_total_;
  s.cancelled_total = cancelled_total_;
  for (const auto& [sweep, queue] : queues_) {
    if (!queue.empty()) s.queued_by_sweep[sweep] = static_cast<int>(queue.size());
  }
  return s;
}

}  // namespace uavfarm::gateway
