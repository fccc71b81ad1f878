// Clocks: the host's clocks, and the time source of paced replay and of recording durations
// behind a seam.
//
// Every live stamp inside radcal is host CLOCK_MONOTONIC (MonotonicNow): it never jumps with NTP or
// the user. Sources that stamp on CLOCK_REALTIME (SocketCAN's kernel receive stamps) are mapped
// onto it with RealtimeToMonotonic at the moment they are read.
//
// Pacing a replay "as recorded" and stopping a recording after N seconds both need a clock that
// tests can control. SteadyClock is the real one (std::chrono::steady_clock, immune to wall-clock
// steps); ManualClock only moves when told to, so a test can check exact due times and durations
// without sleeping.
#pragma once

#include <vector>

#include "radcal/core/time.hpp"

namespace radcal::platform {

/// CLOCK_MONOTONIC now: the host's one time base for live data.
Timestamp MonotonicNow();
/// CLOCK_REALTIME now (Unix epoch).
Timestamp RealtimeNow();
/// A CLOCK_REALTIME stamp taken moments ago (a kernel receive stamp) on CLOCK_MONOTONIC: shifted by
/// the two clocks' difference read now, so that a wall-clock step (NTP, the user) between two
/// frames moves neither of them on the monotonic time base.
Timestamp RealtimeToMonotonic(Timestamp realtime);

class Clock {
 public:
  virtual ~Clock() = default;
  virtual Timestamp Now() = 0;
  /// Returns at or after `deadline` (immediately if it has passed).
  virtual void SleepUntil(Timestamp deadline) = 0;
};

/// std::chrono::steady_clock; Timestamps count from its (arbitrary) epoch.
class SteadyClock final : public Clock {
 public:
  Timestamp Now() override;
  void SleepUntil(Timestamp deadline) override;
};

/// A clock that stands still until SleepUntil or Advance moves it; records every sleep.
class ManualClock final : public Clock {
 public:
  explicit ManualClock(Timestamp start = Timestamp(0)) : now_(start) {}
  Timestamp Now() override { return now_; }
  void SleepUntil(Timestamp deadline) override;
  void Advance(Duration step) { now_ += step; }
  /// Deadlines passed to SleepUntil, in call order.
  const std::vector<Timestamp>& sleeps() const { return sleeps_; }

 private:
  Timestamp now_;
  std::vector<Timestamp> sleeps_;
};

}  // namespace radcal::platform
