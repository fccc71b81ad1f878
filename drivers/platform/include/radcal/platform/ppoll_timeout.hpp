// Deadlines for ppoll() waits. ppoll rather than poll: poll's millisecond timeout would round a
// short wait down to a busy loop or up by a whole millisecond.
#pragma once

#include <time.h>

#include <algorithm>
#include <chrono>

#include "radcal/core/time.hpp"

namespace radcal::platform {

/// now + timeout, with the timeout capped at a day so that Duration::max() cannot overflow.
inline std::chrono::steady_clock::time_point DeadlineAfter(Duration timeout) {
  return std::chrono::steady_clock::now() + std::min<Duration>(timeout, std::chrono::hours(24));
}

/// The time left until `deadline` as ppoll's timespec; zero once the deadline has passed.
inline timespec PpollTimeout(std::chrono::steady_clock::time_point deadline) {
  const auto left = std::chrono::duration_cast<std::chrono::nanoseconds>(
      deadline - std::chrono::steady_clock::now());
  if (left.count() <= 0) return timespec{0, 0};
  return timespec{static_cast<time_t>(left.count() / 1'000'000'000),
                  static_cast<long>(left.count() % 1'000'000'000)};
}

}  // namespace radcal::platform
