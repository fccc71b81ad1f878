// CalibrationParameters: the spatiotemporal calibration of a radar to a camera.
//
// Four things relate the radar's measurements to the camera's egomotion (docs/conventions.md):
//   T_cr   the extrinsic, p_c = R_cr p_r + t_cr (t_cr is the radar origin in the camera frame, m);
//   tau    the time offset, a radar measurement stamped t happened at camera-clock time t + tau;
//   s      the scale of the camera egomotion, metric length = s x camera length (1 when metric).
// The same struct carries an initial guess into the batch solver and the answer out of it.
//
// Scale segments: monocular visual odometry restarts after a tracking loss with a new world frame
// and a new, unrelated scale, and tags every pose with its segment (StampedPose::segment). T_cr and
// tau are properties of the rig and shared by all segments; the scale is one per segment. A source
// with one consistent frame has a single segment, and then `scale` is all there is.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <vector>

#include "radcal/geometry/quaternion.hpp"
#include "radcal/geometry/se3.hpp"

namespace radcal::calib {

/// The scale of the camera poses of one segment (StampedPose::segment).
struct SegmentScale {
  std::uint32_t segment = 0;
  double scale = 1.0;
};

struct CalibrationParameters {
  geometry::SE3<double> T_cr;
  double time_offset_s = 0.0;
  /// The scale of the first segment in time that the calibration kept (of the only one, for a
  /// single-segment source). As a guess: the start of every segment not in segment_scales.
  double scale = 1.0;
  /// One entry per segment. In a result: every segment the calibration kept, in time order,
  /// the first one's scale equal to `scale` (segments too short for a spline are not listed). As
  /// a guess: optional per-segment starts, looked up by segment id.
  std::vector<SegmentScale> segment_scales;

  /// Rotation of T_cr as a unit quaternion [w, x, y, z] with w >= 0.
  Eigen::Vector4d QuaternionWxyz() const {
    return geometry::ToWxyz<double>(geometry::QuaternionFromRotationMatrix<double>(T_cr.R));
  }

  /// The scale of `segment`: its entry in segment_scales, else nullopt.
  std::optional<double> ScaleOf(std::uint32_t segment) const {
    for (const SegmentScale& entry : segment_scales) {
      if (entry.segment == segment) return entry.scale;
    }
    return std::nullopt;
  }
};

}  // namespace radcal::calib
