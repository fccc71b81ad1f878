// ReplayPacer: delivers recorded data at the pace it was recorded, on a clock that tests control.
//
// Every replay (radar logs of each format, candump logs behind the CAN transport seam) offers the
// same two paces. As recorded, the first data stamp is due at once (the clock's time at the first
// DueTime call becomes the origin) and each later stamp when the clock has advanced by the stamp's
// offset from the first, divided by `speed` (2.0 replays twice as fast). A stamp that steps back
// (logs of several interfaces merged) is due at once. The clock is the seam of clock.hpp: the
// SteadyClock for real replay, a ManualClock in tests.
#pragma once

#include <optional>

#include "radcal/core/time.hpp"
#include "radcal/platform/clock.hpp"

namespace radcal::platform {

/// How fast a replay delivers its data.
enum class ReplayPace {
  kAsFastAsPossible,  // at once: offline processing, tests
  kRecorded,          // each item when its stamp is due (ReplayPacer): a live drive re-enacted
};

class ReplayPacer {
 public:
  /// `speed` must be positive and finite (asserted); `clock` must outlive the pacer.
  ReplayPacer(double speed, Clock* clock);

  /// The clock time at which data stamped `stamp` is due. The first call fixes the origin.
  Timestamp DueTime(Timestamp stamp);
  /// Returns once data stamped `stamp` is due (at once if it is already).
  void WaitUntilDue(Timestamp stamp);

  Clock& clock() { return *clock_; }

 private:
  struct Origin {
    Timestamp clock_time;
    Timestamp data_stamp;
  };

  double speed_;
  Clock* clock_;
  std::optional<Origin> origin_;
};

}  // namespace radcal::platform
