// StampedPose: a timed rigid-body pose T_world_body, the unit of camera egomotion (T_wc).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "radcal/core/time.hpp"

namespace radcal {

struct StampedPose {
  Timestamp stamp;
  /// Orientation of the body in the world: p_world = q_world_body * p_body + p_world_body.
  Eigen::Quaterniond q_world_body = Eigen::Quaterniond::Identity();
  Eigen::Vector3d p_world_body = Eigen::Vector3d::Zero();
};

}  // namespace radcal
