// InterpolatePose: the camera pose between two of its samples.
//
// Between two camera poses the motion is taken as uniform: the orientation turns at a constant
// rate about one axis (slerp) and the position moves on the straight line. Whether two samples
// are close enough for that to hold is the caller's question (the calibration's answer is
// BatchCalibrationOptions::max_camera_gap_s).
#pragma once

#include <Eigen/Geometry>

#include "radcal/core/stamped_pose.hpp"
#include "radcal/core/time.hpp"

namespace radcal {

struct InterpolatedPose {
  Eigen::Quaterniond q_world_body;  // unit
  Eigen::Vector3d p_world_body;
};

/// The pose at `t`, for a.stamp <= t <= b.stamp (asserted by neither: t outside extrapolates);
/// `a` itself when both have the same stamp. The quaternions need not be unit (they are
/// normalised first) but must not be zero.
inline InterpolatedPose InterpolatePose(const StampedPose& a, const StampedPose& b, Timestamp t) {
  const double span_s = ToSeconds(b.stamp - a.stamp);
  const double s = span_s > 0.0 ? ToSeconds(t - a.stamp) / span_s : 0.0;
  return {a.q_world_body.normalized().slerp(s, b.q_world_body.normalized()).normalized(),
          (1.0 - s) * a.p_world_body + s * b.p_world_body};
}

}  // namespace radcal
