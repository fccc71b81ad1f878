#include "radcal/platform/clock.hpp"

#include <time.h>

#include <chrono>
#include <cstdint>
#include <thread>

namespace radcal::platform {

namespace {

Timestamp Now(clockid_t clock) {
  timespec ts{};
  // Cannot fail on Linux for these clocks with a valid timespec pointer.
  ::clock_gettime(clock, &ts);
  return Timestamp(static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec);
}

}  // namespace

Timestamp MonotonicNow() {
  return Now(CLOCK_MONOTONIC);
}

Timestamp RealtimeNow() {
  return Now(CLOCK_REALTIME);
}

Timestamp RealtimeToMonotonic(Timestamp realtime) {
  // Read the realtime clock between two monotonic reads and take their mean, so that a preemption
  // between the reads shows as at most half its length.
  const Timestamp before = MonotonicNow();
  const Timestamp wall = RealtimeNow();
  const Timestamp after = MonotonicNow();
  const Timestamp monotonic = before + (after - before) / 2;
  return realtime - (wall - monotonic);
}

Timestamp SteadyClock::Now() {
  const auto since_epoch = std::chrono::steady_clock::now().time_since_epoch();
  return Timestamp(std::chrono::duration_cast<Duration>(since_epoch).count());
}

void SteadyClock::SleepUntil(Timestamp deadline) {
  const std::chrono::steady_clock::time_point until{
      std::chrono::duration_cast<std::chrono::steady_clock::duration>(Duration(deadline.ns()))};
  std::this_thread::sleep_until(until);
}

void ManualClock::SleepUntil(Timestamp deadline) {
  sleeps_.push_back(deadline);
  if (deadline > now_) now_ = deadline;
}

}  // namespace radcal::platform
