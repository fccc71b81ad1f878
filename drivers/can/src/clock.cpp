#include "radcal/can/clock.hpp"

#include <chrono>
#include <thread>

namespace radcal::can {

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

}  // namespace radcal::can
