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

/// The pose at `t`, for t_a <= t <= t_b (asserted by neither: t outside extrapolates);
/// `a` itself when both have the same stamp. The quaternions need not be unit (they are
/// normalised first) but must not be zero.
inline InterpolatedPose InterpolatePose(Timestamp t_a, const Eigen::Quaterniond& q_a,
                                        const Eigen::Vector3d& p_a, Timestamp t_b,
                                        const Eigen::Quaterniond& q_b, const Eigen::Vector3d& p_b,
                                        Timestamp t) {
  const double span_s = ToSeconds(t_b - t_a);
  const double s = span_s > 0.0 ? ToSeconds(t - t_a) / span_s : 0.0;
  return {q_a.normalized().slerp(s, q_b.normalized()).normalized(), (1.0 - s) * p_a + s * p_b};
}

inline InterpolatedPose InterpolatePose(const StampedPose& a, const StampedPose& b, Timestamp t) {
  return InterpolatePose(a.stamp, a.q_world_body, a.p_world_body, b.stamp, b.q_world_body,
                         b.p_world_body, t);
}

}  // namespace radcal
