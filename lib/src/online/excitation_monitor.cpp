#include "radcal/online/excitation_monitor.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <sstream>

#include "radcal/calib/camera_velocity.hpp"
#include "radcal/core/result.hpp"
#include "radcal/radar/ego_velocity_status.hpp"

namespace radcal::online {

namespace {

bool NonNegativeFinite(double x) {
  return x >= 0.0 && std::isfinite(x);
}

// printf into a std::string (the attribute lets -Wformat check every call's literal).
[[gnu::format(printf, 1, 2)]] std::string Format(const char* format, ...) {
  char buffer[160];
  std::va_list args;
  va_start(args, format);
  std::vsnprintf(buffer, sizeof(buffer), format, args);
  va_end(args);
  return buffer;
}

const char* const kKeepTracking = "keep the camera tracking";
const char* const kVaryDirection = "move sideways or up and down as well, not only straight ahead";
const char* const kVarySpeed = "vary the speed: speed up and slow down, stop and go";
const char* const kTooFewStatic = "the radar sees too few static objects";
const char* const kNoRadar = "no radar frames arrive: check the radar";

// The second rotation axis a rig turning about `axis` (camera frame: x right, y down, z forward)
// is missing, in a driver's words.
const char* SecondAxisHint(const Eigen::Vector3d& axis) {
  const Eigen::Vector3d a = axis.cwiseAbs();
  if (a.y() >= a.x() && a.y() >= a.z()) return "drive over a bump or pitch the rig";
  if (a.x() >= a.z()) return "turn left and right as well";
  return "turn left and right or pitch the rig as well";
}

void AddOnce(std::vector<std::string>* list, const std::string& phrase) {
  if (phrase.empty()) return;
  if (std::find(list->begin(), list->end(), phrase) == list->end()) list->push_back(phrase);
}

}  // namespace

bool ExcitationMonitorOptions::IsValid(std::string* error) const {
  if (!NonNegativeFinite(motion.min_second_axis_rate_radps) ||
      !NonNegativeFinite(motion.min_direction_spread)) {
    return Fail(error, "excitation.motion thresholds must be finite and >= 0");
  }
  if (!(motion.min_relative_speed >= 0.0 && motion.min_relative_speed < 1.0)) {
    return Fail(error, "excitation.motion.min_relative_speed must be in [0, 1)");
  }
  if (motion.sample_spacing.count() <= 0) {
    return Fail(error, "excitation.motion.sample_spacing must be positive");
  }
  if (!NonNegativeFinite(min_rms_acceleration_mps2)) {
    return Fail(error, "excitation.min_rms_acceleration_mps2 must be finite and >= 0");
  }
  if (acceleration_lag.count() <= 0)
    return Fail(error, "excitation.acceleration_lag must be positive");
  if (!NonNegativeFinite(min_rms_speed_mps)) {
    return Fail(error, "excitation.min_rms_speed_mps must be finite and >= 0");
  }
  if (min_span.count() < 0 || min_moving_time.count() < 0) {
    return Fail(error, "excitation.min_span and min_moving_time must be >= 0");
  }
  if (!(min_usable_radar_share >= 0.0 && min_usable_radar_share <= 1.0)) {
    return Fail(error, "excitation.min_usable_radar_share must be in [0, 1]");
  }
  if (!(min_camera_coverage >= 0.0 && min_camera_coverage <= 1.0)) {
    return Fail(error, "excitation.min_camera_coverage must be in [0, 1]");
  }
  if (max_radar_gap.count() <= 0) return Fail(error, "excitation.max_radar_gap must be positive");
  return true;
}

const char* ToString(ParameterGroup group) {
  switch (group) {
    case ParameterGroup::kRotation:
      return "rotation";
    case ParameterGroup::kTranslation:
      return "translation";
    case ParameterGroup::kTimeOffset:
      return "time_offset";
    case ParameterGroup::kScale:
      return "scale";
  }
  return "unknown";
}

std::string ExcitationReport::Describe() const {
  std::ostringstream out;
  out << (ready ? "ready" : "not ready");
  if (!needed.empty()) {
    out << ": ";
    for (std::size_t i = 0; i < needed.size(); ++i) out << (i == 0 ? "" : "; ") << needed[i];
  }
  char data[200];
  std::snprintf(
      data, sizeof(data),
      " | %.1f s, radar %zu/%zu usable, camera %.0f %%, moving %.1f s, standstill %.1f s |", span_s,
      usable_radar_frames, radar_frames, 100.0 * camera_coverage, moving_s, standstill_s);
  out << data;
  for (const GroupExcitation& g : groups) {
    char line[160];
    std::snprintf(line, sizeof(line), " %s %s (%s %.3g, needs %.3g)", ToString(g.group),
                  g.shown ? "yes" : (g.required ? "no" : "not needed"), g.measure_name, g.measure,
                  g.threshold);
    out << line;
  }
  return out.str();
}

ExcitationMonitor::ExcitationMonitor(const ExcitationMonitorOptions& options) : options_(options) {
  assert(options.IsValid(nullptr));
}

ExcitationReport ExcitationMonitor::Evaluate(const SlidingWindow& window, Timestamp now) const {
  ExcitationReport report;
  const Timestamp end = window.empty() ? now : std::max(now, window.end());
  const Timestamp begin =
      window.empty() ? end : std::max(end - window.options().length, window.begin());
  report.now = end;
  report.begin = begin;
  report.span_s = ToSeconds(end - begin);

  // Radar: usable share, speed, standstill and moving time.
  double speed_sq_sum = 0.0;
  std::optional<Timestamp> previous;
  std::vector<const WindowRadarFrame*> usable;
  for (const WindowRadarFrame& f : window.radar_frames()) {
    const Timestamp stamp = f.frame.stamp;
    if (stamp < begin || stamp > end) continue;
    ++report.radar_frames;
    const radar::EgoVelocityStatus status = f.ego_velocity.status;
    if (radar::HasEstimate(status)) {
      ++report.usable_radar_frames;
      speed_sq_sum += f.ego_velocity.v_r_mps.squaredNorm();  // zero for a standstill
      usable.push_back(&f);
    }
    if (previous && stamp - *previous <= options_.max_radar_gap) {
      const double interval_s = ToSeconds(stamp - *previous);
      if (status == radar::EgoVelocityStatus::kZero) report.standstill_s += interval_s;
      if (status == radar::EgoVelocityStatus::kOk) report.moving_s += interval_s;
    }
    previous = stamp;
  }
  if (report.radar_frames > 0) {
    report.usable_radar_share =
        static_cast<double>(report.usable_radar_frames) / static_cast<double>(report.radar_frames);
  }
  if (report.usable_radar_frames > 0) {
    report.rms_radar_speed_mps =
        std::sqrt(speed_sq_sum / static_cast<double>(report.usable_radar_frames));
  }
  // Velocity change: each usable frame against the first usable frame at least `lag` later (and
  // not later than lag + max_radar_gap). E|dv|^2 = |dv_true|^2 + tr(P_a) + tr(P_b) for independent
  // frame errors, so the traces come off the mean square.
  double acceleration_sq_sum = 0.0;
  std::size_t pairs = 0;
  std::size_t later = 0;
  for (std::size_t i = 0; i < usable.size(); ++i) {
    const Timestamp t_a = usable[i]->frame.stamp;
    later = std::max(later, i + 1);
    while (later < usable.size() && usable[later]->frame.stamp - t_a < options_.acceleration_lag) {
      ++later;
    }
    if (later == usable.size()) break;
    const Duration lag = usable[later]->frame.stamp - t_a;
    if (lag > options_.acceleration_lag + options_.max_radar_gap) continue;
    const radar::EgoVelocityResult& a = usable[i]->ego_velocity;
    const radar::EgoVelocityResult& b = usable[later]->ego_velocity;
    const double lag_s = ToSeconds(lag);
    acceleration_sq_sum += ((b.v_r_mps - a.v_r_mps).squaredNorm() - a.covariance_v_r.trace() -
                            b.covariance_v_r.trace()) /
                           (lag_s * lag_s);
    ++pairs;
  }
  if (pairs > 0) {
    report.rms_acceleration_mps2 =
        std::sqrt(std::max(0.0, acceleration_sq_sum / static_cast<double>(pairs)));
  }

  // Camera: the share of [begin, end] within max_pose_gap of consecutive poses.
  const Duration max_gap = window.options().max_pose_gap;
  Duration covered{0};
  std::optional<Timestamp> first_pose;
  std::optional<Timestamp> last_pose;
  for (const StampedPose& pose : window.camera_poses()) {
    if (pose.stamp < begin || pose.stamp > end) continue;
    if (!first_pose) first_pose = pose.stamp;
    if (last_pose && pose.stamp - *last_pose <= max_gap) covered += pose.stamp - *last_pose;
    last_pose = pose.stamp;
  }
  if (first_pose && *first_pose - begin <= max_gap) covered += *first_pose - begin;
  if (last_pose && end - *last_pose <= max_gap) covered += end - *last_pose;
  if (end > begin) {
    report.camera_coverage = std::min(1.0, ToSeconds(covered) / ToSeconds(end - begin));
  } else if (last_pose) {
    report.camera_coverage = 1.0;
  }

  // Motion: calib's measures on the longest continuous stretch of the egomotion spline.
  const OnlinePoseSpline* longest = nullptr;
  Duration longest_overlap{0};
  for (const OnlinePoseSpline& piece : window.spline_pieces()) {
    if (!piece.HasCurve()) continue;
    const Duration overlap = std::min(piece.end(), end) - std::max(piece.begin(), begin);
    if (overlap > longest_overlap) {
      longest = &piece;
      longest_overlap = overlap;
    }
  }
  if (longest != nullptr) {
    const calib::CameraVelocity camera = longest->ToCameraVelocity();
    report.motion = calib::MeasureMotionExcitation(camera, options_.motion);
    report.stretch_s = ToSeconds(longest_overlap);
  }

  // Enough usable data.
  const bool span_ok = end - begin >= options_.min_span;
  const bool radar_ok = report.usable_radar_frames >= options_.min_usable_radar_frames &&
                        report.usable_radar_share >= options_.min_usable_radar_share;
  const bool camera_ok = report.camera_coverage >= options_.min_camera_coverage;
  const bool moving_time_ok = report.moving_s >= ToSeconds(options_.min_moving_time);
  report.enough_data = span_ok && radar_ok && camera_ok && moving_time_ok;
  if (!span_ok) {
    AddOnce(&report.needed,
            Format("keep recording: %.0f of %.0f s", report.span_s, ToSeconds(options_.min_span)));
  }
  if (report.radar_frames == 0) {
    AddOnce(&report.needed, kNoRadar);
  } else if (report.usable_radar_share < options_.min_usable_radar_share ||
             (span_ok && report.usable_radar_frames < options_.min_usable_radar_frames)) {
    AddOnce(&report.needed, kTooFewStatic);
  }
  if (!camera_ok) AddOnce(&report.needed, kKeepTracking);
  if (span_ok && !moving_time_ok) {
    AddOnce(&report.needed, Format("keep moving: %.0f s of motion, %.0f s needed", report.moving_s,
                                   ToSeconds(options_.min_moving_time)));
  }

  // The groups.
  const bool moving = report.rms_radar_speed_mps >= options_.min_rms_speed_mps;
  // Without a usable radar frame the speed is unknown, not low: say what is wrong instead.
  std::string faster = kNoRadar;
  if (report.radar_frames > 0) faster = kTooFewStatic;
  if (report.usable_radar_frames > 0) {
    faster = Format("move faster than a slow walk (%.2f m/s, now %.2f m/s)",
                    options_.min_rms_speed_mps, report.rms_radar_speed_mps);
  }
  const std::optional<calib::MotionExcitation>& motion = report.motion;

  GroupExcitation& rotation = report.groups[static_cast<std::size_t>(ParameterGroup::kRotation)];
  rotation.group = ParameterGroup::kRotation;
  rotation.measure_name = "direction_spread";
  rotation.measure = motion ? motion->direction_spread[1] : 0.0;
  rotation.threshold = options_.motion.min_direction_spread;
  rotation.shown = motion && motion->direction_varies && moving;
  if (!rotation.shown) {
    rotation.needed = !motion ? kKeepTracking : !moving ? faster : kVaryDirection;
  }

  GroupExcitation& translation =
      report.groups[static_cast<std::size_t>(ParameterGroup::kTranslation)];
  translation.group = ParameterGroup::kTranslation;
  translation.measure_name = "second_axis_rate_radps";
  translation.measure = motion ? motion->axis_rates_radps[1] : 0.0;
  translation.threshold = options_.motion.min_second_axis_rate_radps;
  translation.shown = motion && motion->rotates_about_two_axes;
  if (!translation.shown) {
    if (!motion) {
      translation.needed = kKeepTracking;
    } else if (motion->axis_rates_radps[0] < translation.threshold) {
      translation.needed = "turn left and right and pitch the rig";
    } else {
      translation.needed = SecondAxisHint(motion->principal_rotation_axis);
    }
  }

  GroupExcitation& time_offset =
      report.groups[static_cast<std::size_t>(ParameterGroup::kTimeOffset)];
  time_offset.group = ParameterGroup::kTimeOffset;
  time_offset.measure_name = "rms_acceleration_mps2";
  time_offset.measure = report.rms_acceleration_mps2;
  time_offset.threshold = options_.min_rms_acceleration_mps2;
  time_offset.shown =
      report.usable_radar_frames > 0 && time_offset.measure >= time_offset.threshold;
  if (!time_offset.shown) {
    time_offset.needed = !moving ? faster : std::string(kVarySpeed);
  }

  GroupExcitation& scale = report.groups[static_cast<std::size_t>(ParameterGroup::kScale)];
  scale.group = ParameterGroup::kScale;
  scale.required = !options_.scale_known;
  scale.measure_name = "rms_speed_mps";
  scale.measure = report.rms_radar_speed_mps;
  scale.threshold = options_.min_rms_speed_mps;
  scale.shown = moving;
  if (!scale.shown && scale.required) scale.needed = faster;

  bool all_shown = true;
  for (const GroupExcitation& g : report.groups) {
    if (g.required && !g.shown) all_shown = false;
    if (g.required) AddOnce(&report.needed, g.needed);
  }
  report.ready = report.enough_data && all_shown;
  return report;
}

}  // namespace radcal::online
