// Clock: the time source of paced replay and of the recorder's duration, behind a seam.
//
// Pacing a replay "as recorded" and stopping a recording after N seconds both need a clock that
// tests can control. SteadyClock is the real one (std::chrono::steady_clock, immune to wall-clock
// steps); ManualClock only moves when told to, so a test can check exact due times and durations
// without sleeping.
#pragma once

#include <vector>

#include "radcal/core/time.hpp"

namespace radcal::can {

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

}  // namespace radcal::can
