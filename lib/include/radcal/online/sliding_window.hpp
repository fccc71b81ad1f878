// SlidingWindow: the last W seconds of radar frames and camera poses that the online calibration
// solves, with each frame's ego-velocity and a continuously maintained spline of the egomotion.
//
// The daemon feeds measurements as they arrive and, when a solve is due, takes a Snapshot (a copy,
// so that a worker can run calib::Calibrate on it while the window goes on). Everything is on one
// time base, the daemon's common clock: the radar's residual offset tau is small against W, so
// both sources are cut at the same instant, end - W, where end is the latest stamp accepted or
// the `now` of the latest Trim. Per measurement:
//   - a radar frame has its ego-velocity estimated once, on arrival (radar::EgoVelocityEstimator),
//     and the result kept beside it; the excitation monitor reads it, nothing estimates it again;
//   - a camera pose extends the egomotion spline (online_pose_spline.hpp) at a bounded cost. A new
//     camera segment (StampedPose::segment: a new world and scale) or a gap longer than
//     max_pose_gap starts a new spline piece; the pieces of the window are kept, oldest first.
// Bounded memory whatever the input rate: at most max_radar_frames frames of at most
// max_points_per_frame points (the first ones, the nearest for a TI sensor, which lists range
// bins in order), max_camera_poses poses and max_spline_pieces pieces; at a cap the oldest entry
// goes (and the window then spans less than W). The work per measurement is amortised O(1):
// deques pushed at the back and popped at the front, a local spline solve, no pass over the window.
//
// Refused, counted and never thrown: non-finite values (a frame with any non-finite point field,
// a pose with a non-finite quaternion, position or covariance), a stamp that is not after the
// previous accepted stamp of the same source, a stamp more than max_ahead_of_clock after the `now`
// of the latest Trim (once Trim has been called: one corrupt far-future stamp would otherwise
// make every later measurement of its source "out of order" and empty the window), a pose whose
// quaternion norm is off 1 by more than max_quaternion_norm_error (the pose is kept as given; the
// spline normalises it). The counters are for the status display.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include "radcal/core/radar_frame.hpp"
#include "radcal/core/stamped_pose.hpp"
#include "radcal/core/time.hpp"
#include "radcal/online/online_pose_spline.hpp"
#include "radcal/radar/ego_velocity_estimator.hpp"
#include "radcal/radar/ego_velocity_options.hpp"
#include "radcal/radar/ego_velocity_result.hpp"
#include "radcal/radar/ego_velocity_status.hpp"

namespace radcal::online {

struct SlidingWindowOptions {
  /// Length W of the window.
  Duration length = std::chrono::seconds(60);
  /// The egomotion spline (knot spacing, free knots, weights).
  OnlinePoseSplineOptions spline;
  /// Per-frame ego-velocity on arrival.
  radar::EgoVelocityOptions ego_velocity;
  /// Consecutive poses further apart than this are a gap: the spline restarts after it.
  Duration max_pose_gap = std::chrono::milliseconds(250);
  /// Memory bounds (see the header comment). The defaults hold 60 s at 60 Hz radar, 120 Hz camera.
  std::size_t max_radar_frames = 3600;
  std::size_t max_points_per_frame = 1024;
  std::size_t max_camera_poses = 7200;
  std::size_t max_spline_pieces = 32;
  /// A pose with | |q| - 1 | above this is refused.
  double max_quaternion_norm_error = 1e-3;
  /// A stamp further than this after the latest Trim's `now` is refused.
  Duration max_ahead_of_clock = std::chrono::seconds(2);

  /// False with a message naming the first invalid field ("window.<field> ...").
  bool IsValid(std::string* error) const;
  /// Every setting of the window and its spline, one "name = value" per line.
  std::string Describe() const;
};

/// Why a measurement was or was not taken.
enum class Admission { kAccepted, kNonFinite, kOutOfOrder, kAheadOfClock, kNonUnitQuaternion };

/// "accepted", "non_finite", "out_of_order", "ahead_of_clock", "non_unit_quaternion".
const char* ToString(Admission admission);

/// What happened to the measurements of one source since construction.
struct SourceCounters {
  std::uint64_t accepted = 0;
  std::uint64_t refused_non_finite = 0;
  /// Stamp not after the previous accepted stamp of the same source.
  std::uint64_t refused_out_of_order = 0;
  /// Stamp beyond the latest Trim's now + max_ahead_of_clock.
  std::uint64_t refused_ahead_of_clock = 0;
  /// Camera only.
  std::uint64_t refused_non_unit_quaternion = 0;
  /// Accepted, then removed (the oldest) because the window held its cap.
  std::uint64_t dropped_by_cap = 0;
  /// Accepted, then removed because it became older than the window.
  std::uint64_t trimmed = 0;

  std::uint64_t refused() const {
    return refused_non_finite + refused_out_of_order + refused_ahead_of_clock +
           refused_non_unit_quaternion;
  }
};

struct SlidingWindowCounters {
  SourceCounters radar;
  SourceCounters camera;
  /// Points cut off frames longer than max_points_per_frame.
  std::uint64_t radar_points_dropped_by_cap = 0;
  /// Spline pieces started (the first one included): camera segments and gaps.
  std::uint64_t spline_pieces_started = 0;
  std::uint64_t spline_pieces_dropped_by_cap = 0;
  /// Poses the spline skipped as closer than its min_pose_spacing (kept in the window).
  std::uint64_t poses_skipped_by_spline = 0;

  /// One line for the status display.
  std::string Describe() const;
};

/// A radar frame of the window with the ego-velocity estimated on its arrival.
struct WindowRadarFrame {
  RadarFrame frame;
  radar::EgoVelocityResult ego_velocity;
};

/// A copy of the window in the form calib::Calibrate takes.
struct WindowSnapshot {
  std::vector<RadarFrame> radar_frames;
  std::vector<StampedPose> camera_poses;
  /// Earliest and latest stamp of the measurements copied (both zero when there are none).
  Timestamp begin;
  Timestamp end;
};

class SlidingWindow {
 public:
  /// Asserts options.IsValid(nullptr); check it first for options from outside.
  explicit SlidingWindow(const SlidingWindowOptions& options = {});

  /// Takes the frame (its points beyond the cap are cut), estimates its ego-velocity, trims.
  Admission AddRadarFrame(RadarFrame frame);
  /// Takes the pose, extends the spline (or starts a piece), trims.
  Admission AddCameraPose(const StampedPose& pose);
  /// Drops everything older than now - W; later measurements are cut against max(now, latest),
  /// and refused beyond now + max_ahead_of_clock.
  void Trim(Timestamp now);

  WindowSnapshot Snapshot() const;

  bool empty() const { return radar_.empty() && poses_.empty(); }
  /// Earliest and latest stamp held, over both sources (both zero when empty).
  Timestamp begin() const;
  Timestamp end() const;

  const std::deque<WindowRadarFrame>& radar_frames() const { return radar_; }
  const std::deque<StampedPose>& camera_poses() const { return poses_; }
  /// The egomotion pieces, oldest first; each lies within the window but for its support.
  const std::deque<OnlinePoseSpline>& spline_pieces() const { return pieces_; }
  /// Frames of the window whose ego-velocity ended in `status`.
  std::size_t CountInWindow(radar::EgoVelocityStatus status) const {
    return status_counts_[static_cast<std::size_t>(status)];
  }
  const SlidingWindowCounters& counters() const { return counters_; }
  const SlidingWindowOptions& options() const { return options_; }

 private:
  static constexpr std::size_t kNumStatuses =
      static_cast<std::size_t>(radar::EgoVelocityStatus::kIllConditioned) + 1;

  bool AheadOfClock(Timestamp stamp) const {
    return clock_ && stamp - *clock_ > options_.max_ahead_of_clock;
  }
  void CutBefore(Timestamp cut);
  void PopRadarFront();

  SlidingWindowOptions options_;
  radar::EgoVelocityEstimator estimator_;
  std::deque<WindowRadarFrame> radar_;
  std::deque<StampedPose> poses_;
  std::deque<OnlinePoseSpline> pieces_;
  std::array<std::size_t, kNumStatuses> status_counts_{};
  std::optional<Timestamp> last_radar_stamp_;
  std::optional<Timestamp> last_pose_stamp_;
  /// The latest instant seen: accepted stamps and Trim's now.
  std::optional<Timestamp> latest_;
  /// The latest Trim's now.
  std::optional<Timestamp> clock_;
  SlidingWindowCounters counters_;
};

}  // namespace radcal::online
