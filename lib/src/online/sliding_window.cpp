#include "radcal/online/sliding_window.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <sstream>
#include <utility>

#include "radcal/core/result.hpp"

namespace radcal::online {

namespace {

bool Finite(const RadarPoint& p) {
  return std::isfinite(p.x_m) && std::isfinite(p.y_m) && std::isfinite(p.z_m) &&
         std::isfinite(p.doppler_mps) && std::isfinite(p.snr_db) && std::isfinite(p.noise_db);
}

bool Finite(const StampedPose& pose) {
  return pose.q_world_body.coeffs().allFinite() && pose.p_world_body.allFinite() &&
         (!pose.covariance || pose.covariance->allFinite());
}

}  // namespace

bool SlidingWindowOptions::IsValid(std::string* error) const {
  if (length.count() <= 0) return Fail(error, "window.length must be positive");
  std::string nested;
  if (!spline.IsValid(&nested)) return Fail(error, "window." + nested);
  if (!ego_velocity.IsValid(&nested)) return Fail(error, "window." + nested);
  if (max_pose_gap < spline.dt)
    return Fail(error, "window.max_pose_gap must be at least spline.dt");
  if (max_radar_frames < 1 || max_points_per_frame < 1 || max_camera_poses < 1 ||
      max_spline_pieces < 1) {
    return Fail(error, "window.max_* caps must be at least 1");
  }
  if (!(max_quaternion_norm_error > 0.0 && max_quaternion_norm_error < 1.0)) {
    return Fail(error, "window.max_quaternion_norm_error must be in (0, 1)");
  }
  if (max_ahead_of_clock.count() < 0) return Fail(error, "window.max_ahead_of_clock must be >= 0");
  return true;
}

std::string SlidingWindowOptions::Describe() const {
  std::ostringstream out;
  out << "length_s = " << ToSeconds(length) << "\n"
      << "max_pose_gap_s = " << ToSeconds(max_pose_gap) << "\n"
      << "max_radar_frames = " << max_radar_frames << "\n"
      << "max_points_per_frame = " << max_points_per_frame << "\n"
      << "max_camera_poses = " << max_camera_poses << "\n"
      << "max_spline_pieces = " << max_spline_pieces << "\n"
      << "max_quaternion_norm_error = " << max_quaternion_norm_error << "\n"
      << "max_ahead_of_clock_s = " << ToSeconds(max_ahead_of_clock) << "\n"
      << "spline.dt_s = " << ToSeconds(spline.dt) << "\n"
      << "spline.free_knots = " << spline.free_knots << "\n"
      << "spline.rotation_sigma_rad = " << spline.rotation_sigma_rad << "\n"
      << "spline.position_sigma_m = " << spline.position_sigma_m << "\n"
      << "spline.min_poses_per_segment = " << spline.min_poses_per_segment << "\n"
      << "spline.angular_acceleration_sigma_radps2 = " << spline.angular_acceleration_sigma_radps2
      << "\n"
      << "spline.linear_acceleration_sigma_mps2 = " << spline.linear_acceleration_sigma_mps2 << "\n"
      << "spline.max_iterations = " << spline.max_iterations << "\n"
      << "spline.first_solve_max_iterations = " << spline.first_solve_max_iterations << "\n"
      << "spline.min_pose_spacing_s = " << ToSeconds(spline.min_pose_spacing) << "\n";
  std::istringstream ego(ego_velocity.Describe());
  for (std::string line; std::getline(ego, line);) out << "ego_velocity." << line << "\n";
  return out.str();
}

const char* ToString(Admission admission) {
  switch (admission) {
    case Admission::kAccepted:
      return "accepted";
    case Admission::kNonFinite:
      return "non_finite";
    case Admission::kOutOfOrder:
      return "out_of_order";
    case Admission::kAheadOfClock:
      return "ahead_of_clock";
    case Admission::kNonUnitQuaternion:
      return "non_unit_quaternion";
  }
  return "unknown";
}

std::string SlidingWindowCounters::Describe() const {
  std::ostringstream out;
  out << "radar " << radar.accepted << " accepted, refused " << radar.refused_non_finite
      << " non-finite / " << radar.refused_out_of_order << " out of order / "
      << radar.refused_ahead_of_clock << " ahead of the clock, " << radar.dropped_by_cap
      << " over the cap, " << radar_points_dropped_by_cap << " points cut; camera "
      << camera.accepted << " accepted, refused " << camera.refused_non_finite << " non-finite / "
      << camera.refused_out_of_order << " out of order / " << camera.refused_ahead_of_clock
      << " ahead of the clock / " << camera.refused_non_unit_quaternion << " non-unit quaternion, "
      << camera.dropped_by_cap << " over the cap; spline " << spline_pieces_started
      << " pieces started, " << spline_pieces_dropped_by_cap << " over the cap, "
      << poses_skipped_by_spline << " poses skipped";
  return out.str();
}

SlidingWindow::SlidingWindow(const SlidingWindowOptions& options)
    : options_(options), estimator_(options.ego_velocity) {
  assert(options.IsValid(nullptr));
}

Admission SlidingWindow::AddRadarFrame(RadarFrame frame) {
  if (!std::all_of(frame.points.begin(), frame.points.end(),
                   [](const RadarPoint& p) { return Finite(p); })) {
    ++counters_.radar.refused_non_finite;
    return Admission::kNonFinite;
  }
  if (last_radar_stamp_ && !(frame.stamp > *last_radar_stamp_)) {
    ++counters_.radar.refused_out_of_order;
    return Admission::kOutOfOrder;
  }
  if (AheadOfClock(frame.stamp)) {
    ++counters_.radar.refused_ahead_of_clock;
    return Admission::kAheadOfClock;
  }
  last_radar_stamp_ = frame.stamp;
  ++counters_.radar.accepted;
  if (frame.points.size() > options_.max_points_per_frame) {
    counters_.radar_points_dropped_by_cap += frame.points.size() - options_.max_points_per_frame;
    frame.points.resize(options_.max_points_per_frame);
  }
  if (radar_.size() >= options_.max_radar_frames) {
    PopRadarFront();
    ++counters_.radar.dropped_by_cap;
  }
  const Timestamp stamp = frame.stamp;
  radar_.push_back(WindowRadarFrame{std::move(frame), {}});
  WindowRadarFrame& added = radar_.back();
  estimator_.Estimate(added.frame, &added.ego_velocity);
  ++status_counts_[static_cast<std::size_t>(added.ego_velocity.status)];
  latest_ = latest_ ? std::max(*latest_, stamp) : stamp;
  CutBefore(*latest_ - options_.length);
  return Admission::kAccepted;
}

Admission SlidingWindow::AddCameraPose(const StampedPose& pose) {
  if (!Finite(pose)) {
    ++counters_.camera.refused_non_finite;
    return Admission::kNonFinite;
  }
  if (!(std::abs(pose.q_world_body.norm() - 1.0) <= options_.max_quaternion_norm_error)) {
    ++counters_.camera.refused_non_unit_quaternion;
    return Admission::kNonUnitQuaternion;
  }
  if (last_pose_stamp_ && !(pose.stamp > *last_pose_stamp_)) {
    ++counters_.camera.refused_out_of_order;
    return Admission::kOutOfOrder;
  }
  if (AheadOfClock(pose.stamp)) {
    ++counters_.camera.refused_ahead_of_clock;
    return Admission::kAheadOfClock;
  }
  const bool new_piece = pieces_.empty() || pose.segment != pieces_.back().segment() ||
                         pose.stamp - *last_pose_stamp_ > options_.max_pose_gap;
  last_pose_stamp_ = pose.stamp;
  ++counters_.camera.accepted;
  if (poses_.size() >= options_.max_camera_poses) {
    poses_.pop_front();
    ++counters_.camera.dropped_by_cap;
  }
  poses_.push_back(pose);
  if (new_piece) {
    if (pieces_.size() >= options_.max_spline_pieces) {
      pieces_.pop_front();
      ++counters_.spline_pieces_dropped_by_cap;
    }
    pieces_.emplace_back(pose, options_.spline);
    ++counters_.spline_pieces_started;
  } else if (!pieces_.back().AddPose(pose)) {
    ++counters_.poses_skipped_by_spline;
  }
  latest_ = latest_ ? std::max(*latest_, pose.stamp) : pose.stamp;
  CutBefore(*latest_ - options_.length);
  return Admission::kAccepted;
}

void SlidingWindow::Trim(Timestamp now) {
  clock_ = clock_ ? std::max(*clock_, now) : now;
  latest_ = latest_ ? std::max(*latest_, now) : now;
  CutBefore(*latest_ - options_.length);
}

void SlidingWindow::CutBefore(Timestamp cut) {
  while (!radar_.empty() && radar_.front().frame.stamp < cut) {
    PopRadarFront();
    ++counters_.radar.trimmed;
  }
  while (!poses_.empty() && poses_.front().stamp < cut) {
    poses_.pop_front();
    ++counters_.camera.trimmed;
  }
  // A piece whose last pose left the window goes whole; only the oldest remaining piece can reach
  // back before the cut (the others start after its last pose).
  while (!pieces_.empty() && pieces_.front().last_stamp() < cut) pieces_.pop_front();
  if (!pieces_.empty()) pieces_.front().TrimBefore(cut);
}

void SlidingWindow::PopRadarFront() {
  --status_counts_[static_cast<std::size_t>(radar_.front().ego_velocity.status)];
  radar_.pop_front();
}

Timestamp SlidingWindow::begin() const {
  if (radar_.empty()) return poses_.empty() ? Timestamp() : poses_.front().stamp;
  if (poses_.empty()) return radar_.front().frame.stamp;
  return std::min(radar_.front().frame.stamp, poses_.front().stamp);
}

Timestamp SlidingWindow::end() const {
  if (radar_.empty()) return poses_.empty() ? Timestamp() : poses_.back().stamp;
  if (poses_.empty()) return radar_.back().frame.stamp;
  return std::max(radar_.back().frame.stamp, poses_.back().stamp);
}

WindowSnapshot SlidingWindow::Snapshot() const {
  WindowSnapshot snapshot;
  snapshot.radar_frames.reserve(radar_.size());
  for (const WindowRadarFrame& f : radar_) snapshot.radar_frames.push_back(f.frame);
  snapshot.camera_poses.assign(poses_.begin(), poses_.end());
  snapshot.begin = begin();
  snapshot.end = end();
  return snapshot;
}

}  // namespace radcal::online
