// ExcitationMonitor: whether the recent motion in the sliding window can show each part of the
// radar-camera calibration, and what motion is still needed, in words a driver can follow.
//
// A solve on a window that cannot show the extrinsic returns "degenerate" after a second of CPU;
// a driver told "drive over a bump" gets a usable window instead. The daemon evaluates the monitor
// once a second (time passed in) and starts a solve when the report is ready. Each parameter group
// is judged by what the constraint s v_c(t + tau) = R_cr v_r(t) - omega_c x t_cr can tell:
//   rotation R_cr    velocity directions compared, blind about the velocity: the direction of
//                    travel in the camera frame must vary (calib's direction spread), while the rig
//                    moves fast enough for the radar's direction to stand above its noise;
//   translation t_cr seen through omega_c x t_cr, blind along the rotation axis: the camera must
//                    turn about two axes (calib's RMS rate about the second principal axis);
//   time offset tau  a shift in time changes nothing while the velocity is constant in the sensor
//                    frames: the velocity must change. Measured on the radar's ego-velocities
//                    (metric, each with its covariance): the RMS of (v_r(t + lag) - v_r(t)) / lag
//                    with the noise's share, tr(P_t) + tr(P_t+lag), taken off the mean square
//                    [m/s^2]. This is d v_r / dt = R_rc (s dv_c/dt + alpha_c x t_cr), what the
//                    residual's derivative with respect to tau is made of; turning at a constant
//                    speed does not count, since a car without side slip keeps v_r along its nose.
//                    Not from the camera spline: its dv_c/dt is pose noise differentiated twice.
//                    RMS |dv_c/dt| / RMS |v_c|, a scale-free try, read 150 /s on a standstill
//                    with 1 mm of pose noise, more than the 8-17 /s of handheld motion;
//   scale s          metric |v_r| against |v_c|: the radar must move well above its noise, the
//                    RMS radar speed over the usable frames [m/s]. Not needed for metric
//                    egomotion (scale_known).
// The first two are calib::MeasureMotionExcitation's measures and thresholds (reused, not derived
// again), on the online spline's angular velocity and velocity direction (camera frame) along the
// longest continuous camera stretch in the window: the closed form runs on one scale segment, and
// a gap in tracking ends a stretch. The spline comes from SlidingWindow, the ego-velocity of every
// frame too; the monitor computes nothing per measurement and walks the window once per call.
//
// Enough usable data, besides the motion: a span of at least min_span, at least
// min_usable_radar_frames frames with an ego-velocity (ok or zero) making up at least
// min_usable_radar_share of the frames, camera poses covering at least min_camera_coverage of the
// span (pose-to-pose intervals up to the window's max_pose_gap count as covered), and at least
// min_moving_time during which the radar reported motion (frames with status ok; frames with
// status zero are standstill).
// ready = enough data and every required group shown.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "radcal/calib/motion_excitation.hpp"
#include "radcal/core/time.hpp"
#include "radcal/online/sliding_window.hpp"

namespace radcal::online {

struct ExcitationMonitorOptions {
  /// Rotation and translation: calib's thresholds (direction spread, second-axis rate) and the
  /// spacing of the samples along the spline.
  calib::MotionExcitationOptions motion;
  /// Time offset: least noise-corrected RMS change of the radar velocity per second over `lag`
  /// [m/s^2]. At 0.03 m/s of ego-velocity noise and 20 frames/s, 0.2 m/s^2 over 60 s bounds the
  /// time offset's standard deviation near sigma_v / (a sqrt(N)) = 4 ms.
  double min_rms_acceleration_mps2 = 0.2;
  Duration acceleration_lag = std::chrono::milliseconds(500);
  /// Scale, and the motion rotation and time offset need: least RMS radar speed [m/s].
  double min_rms_speed_mps = 0.25;
  /// Metric egomotion (s = 1 fixed): the scale group is reported but not required.
  bool scale_known = false;
  /// Enough data (see the header comment).
  Duration min_span = std::chrono::seconds(20);
  Duration min_moving_time = std::chrono::seconds(10);
  std::size_t min_usable_radar_frames = 100;
  double min_usable_radar_share = 0.5;
  double min_camera_coverage = 0.8;
  /// Radar frame intervals longer than this count neither as moving nor as standstill.
  Duration max_radar_gap = std::chrono::milliseconds(500);

  /// False with a message naming the first invalid field ("excitation.<field> ...").
  bool IsValid(std::string* error) const;
};

enum class ParameterGroup { kRotation, kTranslation, kTimeOffset, kScale };
inline constexpr std::size_t kNumParameterGroups = 4;

/// "rotation", "translation", "time_offset", "scale".
const char* ToString(ParameterGroup group);

/// Whether the recent motion shows one parameter group.
struct GroupExcitation {
  ParameterGroup group = ParameterGroup::kRotation;
  bool shown = false;
  /// False for the scale of metric egomotion: reported, not needed for ready.
  bool required = true;
  /// The deciding measure, its name with its unit, and its threshold (shown: measure >=
  /// threshold, and for rotation and time offset the rig moving at min_rms_speed_mps).
  const char* measure_name = "";
  double measure = 0.0;
  double threshold = 0.0;
  /// The motion still needed, empty when shown.
  std::string needed;
};

struct ExcitationReport {
  /// The instant evaluated and the span judged, [begin, now], begin = max(now - W, first data).
  Timestamp now;
  Timestamp begin;
  double span_s = 0.0;

  /// Indexed by ParameterGroup.
  std::array<GroupExcitation, kNumParameterGroups> groups{};
  /// calib's measures on the longest continuous camera stretch, nullopt without one, and the
  /// stretch's length [s].
  std::optional<calib::MotionExcitation> motion;
  double stretch_s = 0.0;
  /// Noise-corrected RMS change of the radar velocity per second [m/s^2].
  double rms_acceleration_mps2 = 0.0;
  /// RMS radar speed over the usable frames (zero ones count as 0) [m/s].
  double rms_radar_speed_mps = 0.0;

  std::size_t radar_frames = 0;
  std::size_t usable_radar_frames = 0;
  double usable_radar_share = 0.0;
  /// Share of [begin, now] covered by camera poses without gaps.
  double camera_coverage = 0.0;
  /// Time the radar reported standstill (zero) and motion (ok) [s].
  double standstill_s = 0.0;
  double moving_s = 0.0;

  bool enough_data = false;
  bool ready = false;
  /// Everything still needed, data first, then motion, each phrase once.
  std::vector<std::string> needed;

  const GroupExcitation& group(ParameterGroup g) const {
    return groups[static_cast<std::size_t>(g)];
  }
  /// One line for the status display and the log.
  std::string Describe() const;
};

class ExcitationMonitor {
 public:
  /// Asserts options.IsValid(nullptr); check it first for options from outside.
  explicit ExcitationMonitor(const ExcitationMonitorOptions& options = {});

  /// Judges the window at `now` (the daemon's common clock; the window is not modified: Trim it
  /// first). A `now` before the window's last stamp is taken as that stamp.
  ExcitationReport Evaluate(const SlidingWindow& window, Timestamp now) const;

  const ExcitationMonitorOptions& options() const { return options_; }

 private:
  ExcitationMonitorOptions options_;
};

}  // namespace radcal::online
