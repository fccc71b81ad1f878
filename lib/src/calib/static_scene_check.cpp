#include "radcal/calib/static_scene_check.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <optional>

#include "radcal/core/pose_interpolation.hpp"
#include "radcal/core/result.hpp"
#include "radcal/radar/direction_noise.hpp"

namespace radcal::calib {
namespace {

/// The radar's pose in the (metric) world of its camera segment at one frame.
struct RadarPose {
  Eigen::Matrix3d R_wr;
  Eigen::Vector3d p_wr;
  std::uint32_t segment = 0;
};

/// One detection of the frame being checked, with what its tolerances need.
struct Detection {
  std::size_t index;  // in the frame
  double range;
  Eigen::Vector3d u;     // unit direction
  Eigen::Vector3d e_az;  // unit tangent along increasing azimuth
  Eigen::Vector3d e_el;  // unit tangent along increasing elevation
  double inv_sigma_az;   // 1 / standard deviation of the azimuth arc difference [1/rad]
  double inv_sigma_el;
};

std::vector<std::size_t> OrderByStamp(std::size_t n, const auto& stamp_of) {
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return stamp_of(a) < stamp_of(b); });
  return order;
}

/// T_wr at camera time t: the camera pose interpolated between the two poses around t (same
/// segment, at most max_gap apart), its position scaled by the segment's scale, times T_cr.
/// Nothing when no such pair exists or the segment has no scale in the calibration.
std::optional<RadarPose> RadarPoseAt(const std::vector<StampedPose>& poses,
                                     const std::vector<std::size_t>& by_time, Timestamp t,
                                     const CalibrationParameters& calibration, Duration max_gap) {
  const auto after =
      std::lower_bound(by_time.begin(), by_time.end(), t,
                       [&](std::size_t i, Timestamp value) { return poses[i].stamp < value; });
  if (after == by_time.end()) return std::nullopt;
  const StampedPose& b = poses[*after];
  if (b.stamp != t && after == by_time.begin()) return std::nullopt;
  const StampedPose& a = b.stamp == t ? b : poses[*(after - 1)];
  if (a.segment != b.segment || b.stamp - a.stamp > max_gap) return std::nullopt;
  const std::optional<double> scale = calibration.segment_scales.empty()
                                          ? std::optional<double>(calibration.scale)
                                          : calibration.ScaleOf(a.segment);
  const auto usable = [](const StampedPose& pose) {
    return pose.q_world_body.coeffs().allFinite() && pose.q_world_body.norm() > 0.5 &&
           pose.p_world_body.allFinite();
  };
  if (!scale || !usable(a) || !usable(b)) {
    return std::nullopt;
  }
  const InterpolatedPose T_wc = InterpolatePose(a, b, t);
  const Eigen::Matrix3d R_wc = T_wc.q_world_body.toRotationMatrix();
  return RadarPose{R_wc * calibration.T_cr.R,
                   *scale * T_wc.p_world_body + R_wc * calibration.T_cr.t, a.segment};
}

}  // namespace

bool StaticSceneOptions::IsValid(std::string* error) const {
  if (!(support_window_s > 0.0 && std::isfinite(support_window_s))) {
    return Fail(error, "static_scene.support_window_s must be positive");
  }
  if (min_supporting_frames < 1) return Fail(error, "static_scene.min_supporting_frames >= 1");
  if (min_neighbour_frames < min_supporting_frames) {
    return Fail(error, "static_scene.min_neighbour_frames must be >= min_supporting_frames");
  }
  if (!(range_sigma_m > 0.0) || !(relative_pose_sigma_m >= 0.0) || !(tolerance_sigmas > 0.0) ||
      !std::isfinite(range_sigma_m + relative_pose_sigma_m + tolerance_sigmas)) {
    return Fail(error, "static_scene: sigmas must be finite, range and tolerance positive");
  }
  if (!(max_unsupported_fraction >= 0.0 && max_unsupported_fraction <= 1.0)) {
    return Fail(error, "static_scene.max_unsupported_fraction must be in [0, 1]");
  }
  return true;
}

StaticSceneResult CheckStaticScene(const std::vector<RadarFrame>& frames,
                                   const std::vector<StampedPose>& camera_poses,
                                   const CalibrationParameters& calibration,
                                   double azimuth_sigma_rad, double elevation_sigma_rad,
                                   double max_camera_gap_s, const StaticSceneOptions& options) {
  StaticSceneResult result;
  result.frames = frames;
  const std::vector<std::size_t> poses_by_time =
      OrderByStamp(camera_poses.size(), [&](std::size_t i) { return camera_poses[i].stamp; });
  const std::vector<std::size_t> frames_by_time =
      OrderByStamp(frames.size(), [&](std::size_t i) { return frames[i].stamp; });
  const Duration tau = DurationFromSeconds(calibration.time_offset_s);
  const Duration max_gap = DurationFromSeconds(max_camera_gap_s);
  const Duration window = DurationFromSeconds(options.support_window_s);
  std::vector<std::optional<RadarPose>> poses(frames.size());
  for (std::size_t k = 0; k < frames.size(); ++k) {
    poses[k] =
        RadarPoseAt(camera_poses, poses_by_time, frames[k].stamp + tau, calibration, max_gap);
  }

  // Tolerances: the difference of two noisy measurements (sqrt 2 of one) and the relative pose.
  const double k2 = options.tolerance_sigmas * options.tolerance_sigmas;
  const double range_tolerance =
      options.tolerance_sigmas *
      std::sqrt(2.0 * options.range_sigma_m * options.range_sigma_m +
                options.relative_pose_sigma_m * options.relative_pose_sigma_m);
  const double pose_sq = options.relative_pose_sigma_m * options.relative_pose_sigma_m;

  std::vector<Detection> detections;
  std::vector<std::size_t> support;
  std::vector<std::size_t> last_supporter;
  std::vector<std::vector<bool>> keep(frames.size());
  for (std::size_t slot = 0; slot < frames_by_time.size(); ++slot) {
    const std::size_t k = frames_by_time[slot];
    const RadarFrame& frame = frames[k];
    keep[k].assign(frame.points.size(), true);
    if (!poses[k]) {
      result.detections_unchecked += frame.points.size();
      continue;
    }
    // The neighbours: frames of the same segment with a pose within the window, in time order.
    std::vector<std::size_t> neighbours;
    for (std::size_t s = slot; s-- > 0;) {
      const std::size_t j = frames_by_time[s];
      if (frame.stamp - frames[j].stamp > window) break;
      if (poses[j] && poses[j]->segment == poses[k]->segment) neighbours.push_back(j);
    }
    for (std::size_t s = slot + 1; s < frames_by_time.size(); ++s) {
      const std::size_t j = frames_by_time[s];
      if (frames[j].stamp - frame.stamp > window) break;
      if (poses[j] && poses[j]->segment == poses[k]->segment) neighbours.push_back(j);
    }
    if (neighbours.size() < options.min_neighbour_frames) {
      result.detections_unchecked += frame.points.size();
      continue;
    }

    detections.clear();
    for (std::size_t i = 0; i < frame.points.size(); ++i) {
      const RadarPoint& p = frame.points[i];
      const Eigen::Vector3d xyz(p.x_m, p.y_m, p.z_m);
      const double range = xyz.norm();
      if (!xyz.allFinite() || range < 1e-3) {
        ++result.detections_unchecked;
        continue;
      }
      const Eigen::Vector3d u = xyz / range;
      // du/daz has the length cos(elevation): the azimuth noise moves the direction by that much
      // of its angle. At the zenith the azimuth is undefined; no radar looks there.
      const radar::DirectionGradients g = radar::DirectionGradientsOf(u);
      const double cos_elevation = g.azimuth.norm();
      if (!(cos_elevation > 1e-9)) {
        ++result.detections_unchecked;
        continue;
      }
      const double arc_az = cos_elevation * azimuth_sigma_rad;
      const double pose_angle_sq = pose_sq / (range * range);
      detections.push_back(
          {i, range, u, g.azimuth / cos_elevation, g.elevation,
           1.0 / std::sqrt(2.0 * arc_az * arc_az + pose_angle_sq),
           1.0 / std::sqrt(2.0 * elevation_sigma_rad * elevation_sigma_rad + pose_angle_sq)});
    }
    std::sort(detections.begin(), detections.end(),
              [](const Detection& a, const Detection& b) { return a.range < b.range; });
    support.assign(detections.size(), 0);
    last_supporter.assign(detections.size(), frames.size());

    const RadarPose& here = *poses[k];
    for (const std::size_t j : neighbours) {
      const RadarPose& there = *poses[j];
      // p in frame k = R_rk^T (R_rj p_j + p_rj - p_rk).
      const Eigen::Matrix3d M = here.R_wr.transpose() * there.R_wr;
      const Eigen::Vector3d b = here.R_wr.transpose() * (there.p_wr - here.p_wr);
      for (const RadarPoint& q : frames[j].points) {
        const Eigen::Vector3d xyz(q.x_m, q.y_m, q.z_m);
        if (!xyz.allFinite()) continue;
        const Eigen::Vector3d p = M * xyz + b;
        const double range = p.norm();
        if (!(range > 1e-3)) continue;
        const Eigen::Vector3d u = p / range;
        auto it =
            std::lower_bound(detections.begin(), detections.end(), range - range_tolerance,
                             [](const Detection& d, double value) { return d.range < value; });
        for (; it != detections.end() && it->range <= range + range_tolerance; ++it) {
          const Eigen::Vector3d d = u - it->u;
          const double a = d.dot(it->e_az) * it->inv_sigma_az;
          const double e = d.dot(it->e_el) * it->inv_sigma_el;
          if (a * a + e * e > k2) continue;
          const auto n = static_cast<std::size_t>(it - detections.begin());
          if (last_supporter[n] != j) {
            last_supporter[n] = j;
            ++support[n];
          }
        }
      }
    }
    for (std::size_t n = 0; n < detections.size(); ++n) {
      ++result.detections_checked;
      if (support[n] < options.min_supporting_frames) {
        keep[k][detections[n].index] = false;
        ++result.detections_unsupported;
      }
    }
  }

  const double unsupported_fraction = result.detections_checked == 0
                                          ? 0.0
                                          : static_cast<double>(result.detections_unsupported) /
                                                static_cast<double>(result.detections_checked);
  const std::string counts = std::to_string(result.detections_unsupported) + " of " +
                             std::to_string(result.detections_checked) +
                             " checked detections have no static world point";
  if (unsupported_fraction > options.max_unsupported_fraction) {
    result.message = counts +
                     ": more than the trajectory and calibration can explain, nothing removed "
                     "(are the camera poses and the radar from the same rig and time?)";
    return result;
  }
  result.applied = true;
  result.message = counts + ", removed";
  for (std::size_t k = 0; k < frames.size(); ++k) {
    std::vector<RadarPoint>& points = result.frames[k].points;
    std::size_t out = 0;
    for (std::size_t i = 0; i < points.size(); ++i) {
      if (keep[k][i]) points[out++] = points[i];
    }
    points.resize(out);
  }
  return result;
}

}  // namespace radcal::calib
