// Timeline: the history of a state directory as a table a person reads: when each radar
// calibrated, when it saw a drift, what it adopted; and, next to a reference (the truth of a
// simulation, a target-based calibration), how far each answer was from it.
//
// One line per history entry, in time order across radars: the time since the first window
// began [s], the radar, the event, the state after it, the extrinsic it carries (rotation vector
// [deg] and t_cr [m] in the camera frame, tau [ms], scale) and the reason for rejections. With a
// reference, the rotation error [deg], translation error [cm] and time-offset error [ms] against
// the reference mounting at that time: a reference may change at one instant (a mounting knock),
// and answers of windows that end after it are compared with the changed mounting.
#pragma once

#include <optional>
#include <string>

#include "radcal/core/time.hpp"
#include "radcal/geometry/se3.hpp"
#include "radcal/state/state_store.hpp"

namespace radcal::state {

struct TimelineReference {
  geometry::SE3<double> T_cr;
  std::optional<double> time_offset_s;
  /// A change of the mounting at this camera-clock time (a knock), to T_cr_after.
  std::optional<Timestamp> changed_at;
  geometry::SE3<double> T_cr_after;
};

std::string FormatTimeline(const StoredState& stored,
                           const std::optional<TimelineReference>& reference);

}  // namespace radcal::state
