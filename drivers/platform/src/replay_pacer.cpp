#include "radcal/platform/replay_pacer.hpp"

#include <cassert>
#include <cmath>

namespace radcal::platform {

ReplayPacer::ReplayPacer(double speed, Clock* clock) : speed_(speed), clock_(clock) {
  assert(speed_ > 0.0 && std::isfinite(speed_));
  assert(clock_ != nullptr);
}

Timestamp ReplayPacer::DueTime(Timestamp stamp) {
  if (!origin_) origin_ = Origin{clock_->Now(), stamp};
  return origin_->clock_time + DurationFromSeconds(ToSeconds(stamp - origin_->data_stamp) / speed_);
}

void ReplayPacer::WaitUntilDue(Timestamp stamp) {
  const Timestamp due = DueTime(stamp);
  if (due > clock_->Now()) clock_->SleepUntil(due);
}

}  // namespace radcal::platform
