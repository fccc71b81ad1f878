#include "radcal/spline/pose_spline_fit.hpp"

#include <ceres/ceres.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "radcal/core/pose_interpolation.hpp"
#include "radcal/core/result.hpp"
#include "radcal/geometry/so3.hpp"
#include "radcal/spline/ceres_spline_helper.hpp"
#include "radcal/spline/knot_grid.hpp"

namespace radcal::spline {

bool PoseSplineFitOptions::IsValid(std::string* error) const {
  if (dt.count() <= 0) return Fail(error, "dt must be positive");
  if (!(rotation_sigma_rad > 0.0)) return Fail(error, "rotation_sigma_rad must be positive");
  if (!(position_sigma_m > 0.0)) return Fail(error, "position_sigma_m must be positive");
  if (min_poses_per_segment < 0) return Fail(error, "min_poses_per_segment must not be negative");
  if (!(angular_acceleration_sigma_radps2 > 0.0)) {
    return Fail(error, "angular_acceleration_sigma_radps2 must be positive");
  }
  if (!(linear_acceleration_sigma_mps2 > 0.0)) {
    return Fail(error, "linear_acceleration_sigma_mps2 must be positive");
  }
  if (max_iterations <= 0) return Fail(error, "max_iterations must be positive");
  return true;
}

namespace {

// Parameter blocks: quaternion [x y z w] and position [x y z] per control point.
using QuaternionBlock = std::array<double, 4>;
using PositionBlock = std::array<double, 3>;

template <int K>
struct RotationResidual {
  Eigen::Matrix3d R_meas_transposed;
  double u;
  double inv_dt_s;
  double inv_sigma;

  template <typename T>
  bool operator()(T const* const* quaternions, T* residual) const {
    So3Kinematics<T> kin;
    CeresSplineHelper<K>::template EvaluateSo3Segment<0, T>(quaternions, T(u), inv_dt_s, true,
                                                            &kin);
    const geometry::Matrix3<T> R_error = R_meas_transposed.cast<T>() * kin.R_wb;
    Eigen::Map<geometry::Vector3<T>> r(residual);
    r = geometry::LogSO3<T>(R_error) * T(inv_sigma);
    return true;
  }
};

template <int K>
struct PositionResidual {
  Eigen::Vector3d p_meas;
  double u;
  double inv_dt_s;
  double inv_sigma;

  template <typename T>
  bool operator()(T const* const* positions, T* residual) const {
    geometry::Vector3<T> p;
    CeresSplineHelper<K>::template EvaluateVectorSegment<0, 3, T>(positions, T(u), inv_dt_s, &p);
    Eigen::Map<geometry::Vector3<T>> r(residual);
    r = (p - p_meas.cast<T>()) * T(inv_sigma);
    return true;
  }
};

// Prior alpha_b(mid-segment) ~ 0 for a segment with little data.
template <int K>
struct AngularAccelerationPrior {
  double inv_dt_s;
  double inv_sigma;

  template <typename T>
  bool operator()(T const* const* quaternions, T* residual) const {
    So3Kinematics<T> kin;
    CeresSplineHelper<K>::template EvaluateSo3Segment<2, T>(quaternions, T(0.5), inv_dt_s, false,
                                                            &kin);
    Eigen::Map<geometry::Vector3<T>> r(residual);
    r = kin.alpha_b * T(inv_sigma);
    return true;
  }
};

// Prior p''(mid-segment) ~ 0 for a segment with little data.
template <int K>
struct LinearAccelerationPrior {
  double inv_dt_s;
  double inv_sigma;

  template <typename T>
  bool operator()(T const* const* positions, T* residual) const {
    geometry::Vector3<T> a;
    CeresSplineHelper<K>::template EvaluateVectorSegment<2, 3, T>(positions, T(0.5), inv_dt_s, &a);
    Eigen::Map<geometry::Vector3<T>> r(residual);
    r = a * T(inv_sigma);
    return true;
  }
};

template <typename Functor>
ceres::CostFunction* MakeSegmentCost(Functor* functor, int num_blocks, int block_size) {
  auto* cost = new ceres::DynamicAutoDiffCostFunction<Functor, 4>(functor);
  for (int j = 0; j < num_blocks; ++j) cost->AddParameterBlock(block_size);
  cost->SetNumResiduals(3);
  return cost;
}

// Pose at time t, clamped to the samples, for a start only: InterpolatePose between the
// neighbours, however far apart (a gap is bridged by the fit's smoothness prior, not refused).
InterpolatedPose StartPoseAt(const std::vector<StampedPose>& poses, Timestamp t) {
  if (t <= poses.front().stamp) return InterpolatePose(poses.front(), poses.front(), t);
  if (t >= poses.back().stamp) return InterpolatePose(poses.back(), poses.back(), t);
  const auto after =
      std::upper_bound(poses.begin(), poses.end(), t,
                       [](Timestamp time, const StampedPose& pose) { return time < pose.stamp; });
  return InterpolatePose(*(after - 1), *after, t);
}

}  // namespace

template <int K>
Result<PoseSplineFit<K>> FitPoseSpline(const std::vector<StampedPose>& poses,
                                       const PoseSplineFitOptions& options) {
  std::string option_error;
  if (!options.IsValid(&option_error)) {
    return Error{ErrorCode::kInvalidArgument, "pose spline fit options: " + option_error};
  }
  if (poses.size() < static_cast<std::size_t>(K)) {
    return Error{ErrorCode::kInvalidArgument, "pose spline fit: " + std::to_string(poses.size()) +
                                                  " poses, an order-" + std::to_string(K) +
                                                  " spline needs at least " + std::to_string(K)};
  }
  for (std::size_t i = 1; i < poses.size(); ++i) {
    if (!(poses[i].stamp > poses[i - 1].stamp)) {
      return Error{ErrorCode::kInvalidArgument,
                   "pose spline fit: stamps must increase strictly, pose " + std::to_string(i) +
                       " at " + std::to_string(poses[i].stamp.ns()) + " ns follows " +
                       std::to_string(poses[i - 1].stamp.ns()) + " ns"};
    }
  }
  const Duration span = poses.back().stamp - poses.front().stamp;
  if (span < options.dt) {
    return Error{ErrorCode::kInvalidArgument,
                 "pose spline fit: poses span " + std::to_string(ToSeconds(span)) +
                     " s, shorter than one segment (dt = " + std::to_string(ToSeconds(options.dt)) +
                     " s)"};
  }

  // Grid: t0 at the first pose; the last pose must lie strictly before the end of the domain.
  const KnotGrid grid(poses.front().stamp, options.dt);
  const std::size_t num_segments = grid.Locate(poses.back().stamp).index + 1;
  const std::size_t num_knots = num_segments + K - 1;
  const double inv_dt_s = grid.inv_dt_s();

  // Initial control points: the pose where each basis function peaks, at knot time shifted by
  // (K - 2) / 2 knots (a cumulative B-spline lags its control points by that much).
  std::vector<QuaternionBlock> quaternions(num_knots);
  std::vector<PositionBlock> positions(num_knots);
  for (std::size_t i = 0; i < num_knots; ++i) {
    const double knot_offset = static_cast<double>(i) - 0.5 * (K - 2);
    const Timestamp peak(grid.t0().ns() +
                         std::llround(knot_offset * static_cast<double>(grid.dt_ns())));
    const InterpolatedPose start = StartPoseAt(poses, peak);
    Eigen::Map<Eigen::Vector4d>(quaternions[i].data()) = start.q_world_body.coeffs();
    Eigen::Map<Eigen::Vector3d>(positions[i].data()) = start.p_world_body;
  }

  ceres::Problem problem;
  std::vector<std::size_t> poses_per_segment(num_segments, 0);
  std::vector<double*> rotation_blocks(K);
  std::vector<double*> position_blocks(K);
  auto bind_segment = [&](std::size_t segment) {
    for (int j = 0; j < K; ++j) {
      rotation_blocks[j] = quaternions[segment + j].data();
      position_blocks[j] = positions[segment + j].data();
    }
  };
  for (const StampedPose& pose : poses) {
    const SegmentPosition seg = grid.Locate(pose.stamp);
    ++poses_per_segment[seg.index];
    bind_segment(seg.index);
    const Eigen::Matrix3d R_meas = pose.q_world_body.normalized().toRotationMatrix();
    problem.AddResidualBlock(
        MakeSegmentCost(new RotationResidual<K>{R_meas.transpose(), seg.u, inv_dt_s,
                                                1.0 / options.rotation_sigma_rad},
                        K, 4),
        nullptr, rotation_blocks);
    problem.AddResidualBlock(
        MakeSegmentCost(new PositionResidual<K>{pose.p_world_body, seg.u, inv_dt_s,
                                                1.0 / options.position_sigma_m},
                        K, 3),
        nullptr, position_blocks);
  }
  std::size_t num_regularized = 0;
  for (std::size_t segment = 0; segment < num_segments; ++segment) {
    if (poses_per_segment[segment] >= static_cast<std::size_t>(options.min_poses_per_segment)) {
      continue;
    }
    ++num_regularized;
    bind_segment(segment);
    problem.AddResidualBlock(MakeSegmentCost(
                                 new AngularAccelerationPrior<K>{
                                     inv_dt_s, 1.0 / options.angular_acceleration_sigma_radps2},
                                 K, 4),
                             nullptr, rotation_blocks);
    problem.AddResidualBlock(
        MakeSegmentCost(
            new LinearAccelerationPrior<K>{inv_dt_s, 1.0 / options.linear_acceleration_sigma_mps2},
            K, 3),
        nullptr, position_blocks);
  }
  for (QuaternionBlock& q : quaternions) {
    problem.SetManifold(q.data(), new ceres::EigenQuaternionManifold);
  }

  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  solver_options.max_num_iterations = options.max_iterations;
  solver_options.num_threads = 1;
  solver_options.function_tolerance = 1e-12;
  solver_options.gradient_tolerance = 1e-14;
  solver_options.parameter_tolerance = 1e-12;
  ceres::Solver::Summary solver_summary;
  ceres::Solve(solver_options, &problem, &solver_summary);
  if (!solver_summary.IsSolutionUsable()) {
    return Error{
        ErrorCode::kFailedPrecondition,
        "pose spline fit: solver ended without a usable solution: " + solver_summary.message};
  }

  PoseSplineFit<K> fit{So3Spline<K>(grid.t0(), grid.dt()), R3Spline<K>(grid.t0(), grid.dt()), {}};
  for (std::size_t i = 0; i < num_knots; ++i) {
    const Eigen::Map<const Eigen::Quaterniond> q(quaternions[i].data());
    fit.rotation.PushBack(q.normalized().toRotationMatrix());
    fit.position.PushBack(Eigen::Map<const Eigen::Vector3d>(positions[i].data()));
  }

  PoseSplineFitSummary& summary = fit.summary;
  summary.num_poses = poses.size();
  summary.num_knots = num_knots;
  summary.num_regularized_segments = num_regularized;
  summary.num_iterations = static_cast<int>(solver_summary.iterations.size());
  double sum_rotation_sq = 0.0;
  double sum_position_sq = 0.0;
  for (const StampedPose& pose : poses) {
    const Eigen::Matrix3d R_meas = pose.q_world_body.normalized().toRotationMatrix();
    const double angle =
        geometry::LogSO3<double>(R_meas.transpose() * fit.rotation.Evaluate(pose.stamp)).norm();
    const double distance = (fit.position.Value(pose.stamp) - pose.p_world_body).norm();
    sum_rotation_sq += angle * angle;
    sum_position_sq += distance * distance;
    summary.max_rotation_rad = std::max(summary.max_rotation_rad, angle);
    summary.max_position_m = std::max(summary.max_position_m, distance);
  }
  const double n = static_cast<double>(poses.size());
  summary.rms_rotation_rad = std::sqrt(sum_rotation_sq / n);
  summary.rms_position_m = std::sqrt(sum_position_sq / n);
  return fit;
}

template Result<PoseSplineFit<4>> FitPoseSpline<4>(const std::vector<StampedPose>&,
                                                   const PoseSplineFitOptions&);
template Result<PoseSplineFit<5>> FitPoseSpline<5>(const std::vector<StampedPose>&,
                                                   const PoseSplineFitOptions&);

}  // namespace radcal::spline
