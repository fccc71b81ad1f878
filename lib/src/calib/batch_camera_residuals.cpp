// The camera residuals of the batch problem: the AutoDiffCostFunction instantiations of
// residual_camera_pose.hpp live here alone.
#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <optional>
#include <vector>

#include "batch_problem.hpp"
#include "radcal/calib/residual_camera_pose.hpp"

namespace radcal::calib::batch {
namespace {

// L^T with L L^T = (covariance + floor)^-1 for a pose's own covariance, or nothing when the
// covariance is not usable (not finite, not positive definite). The floors keep a pose that
// claims near-perfect accuracy from outweighing everything else, as they do for the common sigma.
std::optional<Eigen::Matrix<double, 6, 6>> PoseSqrtInformation(
    const Eigen::Matrix<double, 6, 6>& covariance, const BatchCalibrationOptions& options) {
  if (!covariance.allFinite()) return std::nullopt;
  Eigen::Matrix<double, 6, 6> floored = 0.5 * (covariance + covariance.transpose());
  floored.diagonal().head<3>().array() +=
      options.camera_rotation_sigma_floor_rad * options.camera_rotation_sigma_floor_rad;
  floored.diagonal().tail<3>().array() +=
      options.camera_position_sigma_floor * options.camera_position_sigma_floor;
  const Eigen::LLT<Eigen::Matrix<double, 6, 6>> covariance_llt(floored);
  if (covariance_llt.info() != Eigen::Success) return std::nullopt;
  const Eigen::Matrix<double, 6, 6> information =
      covariance_llt.solve(Eigen::Matrix<double, 6, 6>::Identity());
  const Eigen::LLT<Eigen::Matrix<double, 6, 6>> information_llt(information);
  if (information_llt.info() != Eigen::Success) return std::nullopt;
  return Eigen::Matrix<double, 6, 6>(information_llt.matrixU());
}

// One pose on spline segment `seg`: a whole-pose block when the pose carries a usable
// covariance, else a rotation and a position block with the segment's common sigmas.
void AddPoseResidual(const StampedPose& pose, SegmentProblem& segment,
                     const spline::SegmentPosition& seg, double inv_dt, BatchProblem* batch) {
  std::vector<double*> q_blocks, p_blocks;
  for (std::size_t j = 0; j < 4; ++j) {
    q_blocks.push_back(segment.rotation_knots[seg.index + j].data());
    p_blocks.push_back(segment.position_knots[seg.index + j].data());
  }
  const Eigen::Matrix3d R_wc_meas = pose.q_world_body.normalized().toRotationMatrix();
  const std::optional<Eigen::Matrix<double, 6, 6>> sqrt_information =
      pose.covariance ? PoseSqrtInformation(*pose.covariance, batch->options) : std::nullopt;
  if (sqrt_information) {
    std::vector<double*> blocks = q_blocks;
    blocks.insert(blocks.end(), p_blocks.begin(), p_blocks.end());
    ceres::CostFunction* pose_cost =
        CameraPoseResidual::Create(R_wc_meas, pose.p_world_body, seg.u, inv_dt, *sqrt_information);
    batch->problem.AddResidualBlock(pose_cost, &batch->camera_pose_loss, blocks);
    batch->camera_blocks.push_back(
        {pose_cost, blocks, CameraBlock::Kind::kPose, 1.0, sqrt_information->inverse()});
    return;
  }
  ceres::CostFunction* rotation_cost =
      CameraRotationResidual::Create(R_wc_meas, seg.u, inv_dt, segment.rotation_sigma);
  ceres::CostFunction* position_cost =
      CameraPositionResidual::Create(pose.p_world_body, seg.u, inv_dt, segment.position_sigma);
  batch->problem.AddResidualBlock(rotation_cost, &batch->camera_rotation_loss, q_blocks);
  batch->problem.AddResidualBlock(position_cost, &batch->camera_position_loss, p_blocks);
  batch->camera_blocks.push_back({rotation_cost, q_blocks, CameraBlock::Kind::kRotation,
                                  segment.rotation_sigma, Eigen::Matrix<double, 6, 6>::Identity()});
  batch->camera_blocks.push_back({position_cost, p_blocks, CameraBlock::Kind::kPosition,
                                  segment.position_sigma, Eigen::Matrix<double, 6, 6>::Identity()});
}

}  // namespace

void AddCameraResiduals(const std::vector<StampedPose>& camera_poses, BatchProblem* batch,
                        DataCounts* counts) {
  const spline::PoseSplineFitOptions fit_options = PrefitOptions(batch->options);
  batch->camera_blocks.reserve(2 * camera_poses.size());
  for (SegmentProblem& segment : batch->segments) {
    const spline::So3Spline<4>& rotation_fit = segment.fit.rotation;
    const spline::KnotGrid& grid = rotation_fit.grid();
    const double inv_dt = grid.inv_dt_s();
    const std::size_t num_spline_segments = rotation_fit.num_segments();
    std::vector<int> poses_per_spline_segment(num_spline_segments, 0);
    for (std::size_t i = segment.run.begin; i < segment.run.end; ++i) {
      const StampedPose& pose = camera_poses[i];
      if (!rotation_fit.Contains(pose.stamp)) {
        ++counts->camera_poses_rejected;
        continue;
      }
      const spline::SegmentPosition seg = grid.Locate(pose.stamp);
      ++poses_per_spline_segment[seg.index];
      AddPoseResidual(pose, segment, seg, inv_dt, batch);
      ++counts->camera_poses_used;
    }
    // Camera gaps: the same weak acceleration prior as the pre-fit, on the same spline segments.
    for (std::size_t s = 0; s < num_spline_segments; ++s) {
      if (poses_per_spline_segment[s] >= fit_options.min_poses_per_segment) continue;
      std::vector<double*> blocks;
      for (std::size_t j = 0; j < 4; ++j) blocks.push_back(segment.rotation_knots[s + j].data());
      for (std::size_t j = 0; j < 4; ++j) blocks.push_back(segment.position_knots[s + j].data());
      batch->problem.AddResidualBlock(
          SplineAccelerationPrior::Create(inv_dt, fit_options.angular_acceleration_sigma_radps2,
                                          fit_options.linear_acceleration_sigma_mps2),
          nullptr, blocks);
    }
  }
}

}  // namespace radcal::calib::batch
