// Scale segments for the calibration tests: a simulated camera trajectory cut into pieces, each
// moved into its own world frame and scale, the way monocular odometry restarts after a loss.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "radcal/core/stamped_pose.hpp"
#include "radcal/core/time.hpp"
#include "radcal/sim/random.hpp"

namespace radcal::calib::testing {

/// One piece of the cut: the poses with stamps in [begin_s, end_s) after the first pose get
/// segment id `id` and are divided in length by `length_factor` (so the piece's scale is the
/// input's scale times length_factor).
struct Piece {
  double begin_s = 0.0;
  double end_s = 0.0;
  std::uint32_t id = 0;
  double length_factor = 1.0;
};

/// The poses of `pieces` (others are left out: gaps), each piece in a random world frame drawn
/// from `seed`: p' = (R_a p + t_a) / length_factor, R' = R_a R. A pose covariance is carried into
/// the new frame (rotation part rotated by R_a, position part rotated and divided).
inline std::vector<StampedPose> CutIntoSegments(const std::vector<StampedPose>& poses,
                                                const std::vector<Piece>& pieces,
                                                std::uint64_t seed) {
  sim::Random rng(seed);
  std::vector<StampedPose> out;
  const Timestamp t0 = poses.front().stamp;
  for (const Piece& piece : pieces) {
    const Eigen::Matrix3d R_a = rng.Rotation();
    const Eigen::Vector3d t_a(rng.Uniform(-5.0, 5.0), rng.Uniform(-5.0, 5.0),
                              rng.Uniform(-5.0, 5.0));
    const Eigen::Quaterniond q_a(R_a);
    const double f = 1.0 / piece.length_factor;
    for (const StampedPose& pose : poses) {
      const double t_s = ToSeconds(pose.stamp - t0);
      if (t_s < piece.begin_s || !(t_s < piece.end_s)) continue;
      StampedPose moved = pose;
      moved.segment = piece.id;
      moved.q_world_body = (q_a * pose.q_world_body).normalized();
      moved.p_world_body = f * (R_a * pose.p_world_body + t_a);
      if (pose.covariance) {
        Eigen::Matrix<double, 6, 6> J = Eigen::Matrix<double, 6, 6>::Zero();
        J.topLeftCorner<3, 3>() = R_a;
        J.bottomRightCorner<3, 3>() = f * R_a;
        moved.covariance = Eigen::Matrix<double, 6, 6>(J * *pose.covariance * J.transpose());
      }
      out.push_back(moved);
    }
  }
  return out;
}

}  // namespace radcal::calib::testing
