#include "radcal/online/online_pose_spline.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <utility>

#include "radcal/core/pose_interpolation.hpp"
#include "radcal/core/result.hpp"
#include "radcal/geometry/so3.hpp"

namespace radcal::online {

namespace {

constexpr int kK = OnlinePoseSpline::kOrder;

// Added to the normal equations' diagonal so that a direction no residual sees (none should be
// left, see the prior) cannot make the solve fail; 1e-12 of a pose residual's weight at the
// default sigmas.
constexpr double kDamping = 1e-6;

bool PositiveFinite(double x) {
  return x > 0.0 && std::isfinite(x);
}

}  // namespace

bool OnlinePoseSplineOptions::IsValid(std::string* error) const {
  if (dt.count() <= 0) return Fail(error, "spline.dt must be positive");
  if (free_knots <= kK || free_knots > 64)
    return Fail(error, "spline.free_knots must be in [5, 64]");
  if (!PositiveFinite(rotation_sigma_rad))
    return Fail(error, "spline.rotation_sigma_rad must be > 0");
  if (!PositiveFinite(position_sigma_m)) return Fail(error, "spline.position_sigma_m must be > 0");
  if (min_poses_per_segment < 0) return Fail(error, "spline.min_poses_per_segment must be >= 0");
  if (!PositiveFinite(angular_acceleration_sigma_radps2)) {
    return Fail(error, "spline.angular_acceleration_sigma_radps2 must be > 0");
  }
  if (!PositiveFinite(linear_acceleration_sigma_mps2)) {
    return Fail(error, "spline.linear_acceleration_sigma_mps2 must be > 0");
  }
  if (max_iterations < 1 || first_solve_max_iterations < 1) {
    return Fail(error, "spline.max_iterations and first_solve_max_iterations must be >= 1");
  }
  if (min_pose_spacing.count() < 0 || min_pose_spacing >= dt) {
    return Fail(error, "spline.min_pose_spacing must be in [0, dt)");
  }
  return true;
}

spline::PoseSplineFitOptions OnlinePoseSplineOptions::BatchEquivalent() const {
  spline::PoseSplineFitOptions batch;
  batch.dt = dt;
  batch.rotation_sigma_rad = rotation_sigma_rad;
  batch.position_sigma_m = position_sigma_m;
  batch.min_poses_per_segment = min_poses_per_segment;
  batch.angular_acceleration_sigma_radps2 = angular_acceleration_sigma_radps2;
  batch.linear_acceleration_sigma_mps2 = linear_acceleration_sigma_mps2;
  return batch;
}

OnlinePoseSpline::OnlinePoseSpline(const StampedPose& first, const OnlinePoseSplineOptions& options)
    : options_(options),
      rotation_(first.stamp, options.dt),
      position_(first.stamp, options.dt),
      first_stamp_(first.stamp),
      last_stamp_(first.stamp),
      last_used_stamp_(first.stamp),
      segment_(first.segment),
      poses_added_(1),
      poses_used_(1) {
  assert(options.IsValid(nullptr));
  const Eigen::Quaterniond q = first.q_world_body.normalized();
  recent_.push_back({first.stamp, q, q.toRotationMatrix(), first.p_world_body});
  // Segment 0 needs control points 0 .. K-1; the first solve replaces them.
  for (int i = 0; i < kK; ++i) {
    rotation_.PushBack(recent_.back().R_wc);
    position_.PushBack(first.p_world_body);
  }
}

bool OnlinePoseSpline::AddPose(const StampedPose& pose) {
  assert(pose.stamp > last_stamp_);
  last_stamp_ = pose.stamp;
  ++poses_added_;
  if (pose.stamp - last_used_stamp_ < options_.min_pose_spacing) return false;
  last_used_stamp_ = pose.stamp;
  ++poses_used_;
  const Eigen::Quaterniond q = pose.q_world_body.normalized();
  recent_.push_back({pose.stamp, q, q.toRotationMatrix(), pose.p_world_body});
  AppendKnotsFor(pose.stamp);
  if (solved_) {
    Solve(FirstFree(), options_.max_iterations);
  } else if (poses_used_ >= static_cast<std::size_t>(kK) &&
             pose.stamp - first_stamp_ >= options_.dt) {
    // The batch fit's minimum: from here on every control point has data or a prior.
    InitialiseKnotsFromPoses();
    Solve(0, options_.first_solve_max_iterations);
    solved_ = true;
  }
  DropUnneededPoses();
  return true;
}

void OnlinePoseSpline::TrimBefore(Timestamp begin) {
  if (!solved_) return;
  // Control point 0 only shapes segment 0. It goes once that segment ends at or before `begin`
  // and control points 0 .. K-1 are all held (so no kept pose lies in segment 0).
  while (FirstFree() >= static_cast<std::size_t>(kK) && rotation_.grid().KnotTime(1) <= begin) {
    rotation_.PopFront();
    position_.PopFront();
  }
}

std::optional<calib::CameraVelocitySample> OnlinePoseSpline::Evaluate(Timestamp t) const {
  if (!Contains(t)) return std::nullopt;
  // The quantities of calib::CameraVelocity::Evaluate, from the same two splines.
  const spline::So3Kinematics<double> kin = rotation_.Kinematics<2>(t, true);
  const Eigen::Vector3d dp_w = position_.FirstDerivative(t);
  const Eigen::Vector3d ddp_w = position_.SecondDerivative(t);
  calib::CameraVelocitySample sample;
  sample.v_c = kin.R_wb.transpose() * dp_w;
  sample.omega_c_radps = kin.omega_b;
  sample.dv_c_dt = -kin.omega_b.cross(sample.v_c) + kin.R_wb.transpose() * ddp_w;
  sample.alpha_c_radps2 = kin.alpha_b;
  return sample;
}

calib::CameraVelocity OnlinePoseSpline::ToCameraVelocity() const {
  assert(solved_);
  spline::PoseSplineFit<kK> fit{rotation_, position_, {}};
  fit.summary.num_poses = poses_used_;
  fit.summary.num_knots = rotation_.num_knots();
  return calib::CameraVelocity(std::move(fit));
}

std::size_t OnlinePoseSpline::FirstFree() const {
  const std::size_t n = rotation_.num_knots();
  const auto free = static_cast<std::size_t>(options_.free_knots);
  return n > free ? n - free : 0;
}

void OnlinePoseSpline::AppendKnotsFor(Timestamp t) {
  const std::size_t needed = rotation_.grid().Locate(t).index + kK;
  while (rotation_.num_knots() < needed) {
    // Constant rate and velocity from the last two control points; the solve moves it.
    const std::size_t n = rotation_.num_knots();
    const Eigen::Matrix3d& R_last = rotation_.knot(n - 1);
    rotation_.PushBack(R_last * geometry::ExpSO3<double>(rotation_.relative_rotation(n - 2)));
    position_.PushBack(2.0 * position_.knot(n - 1) - position_.knot(n - 2));
  }
}

void OnlinePoseSpline::InitialiseKnotsFromPoses() {
  // As the batch fit: each control point starts at the pose interpolated where its basis
  // function peaks, (K - 2) / 2 knots before its own knot time (clamped to the poses).
  const spline::KnotGrid& grid = rotation_.grid();
  for (std::size_t i = 0; i < rotation_.num_knots(); ++i) {
    const Timestamp peak =
        Timestamp(grid.KnotTime(i).ns() - static_cast<std::int64_t>(kK - 2) * grid.dt_ns() / 2);
    Eigen::Quaterniond q;
    Eigen::Vector3d p;
    if (peak <= recent_.front().stamp) {
      q = recent_.front().q_wc;
      p = recent_.front().p_wc;
    } else if (peak >= recent_.back().stamp) {
      q = recent_.back().q_wc;
      p = recent_.back().p_wc;
    } else {
      const auto after = std::upper_bound(
          recent_.begin(), recent_.end(), peak,
          [](Timestamp time, const RecentPose& pose) { return time < pose.stamp; });
      const auto before = after - 1;
      const InterpolatedPose between = InterpolatePose(
          before->stamp, before->q_wc, before->p_wc, after->stamp, after->q_wc, after->p_wc, peak);
      q = between.q_world_body;
      p = between.p_world_body;
    }
    rotation_.SetKnot(i, q.toRotationMatrix());
    position_.SetKnot(i, p);
  }
}

void OnlinePoseSpline::Solve(std::size_t first_free, int max_iterations) {
  const std::size_t num_segments = rotation_.num_segments();
  // Segments that touch a free control point: first_free - (K - 1) .. num_segments - 1.
  const std::size_t first_segment = first_free >= kK - 1 ? first_free - (kK - 1) : 0;
  const spline::KnotGrid& grid = rotation_.grid();
  sparse_segments_.clear();
  std::size_t poses = 0;
  auto pose_it = recent_.begin();
  for (std::size_t segment = first_segment; segment < num_segments; ++segment) {
    const Timestamp segment_end = grid.KnotTime(segment + 1);
    int count = 0;
    for (; pose_it != recent_.end() && pose_it->stamp < segment_end; ++pose_it) {
      if (grid.Locate(pose_it->stamp).index == segment) ++count;
    }
    poses += static_cast<std::size_t>(count);
    if (count < options_.min_poses_per_segment) sparse_segments_.push_back(segment);
  }
  SolvePosition(first_free);
  last_work_.rotation_iterations = SolveRotation(first_free, max_iterations);
  last_work_.poses = poses;
  last_work_.priors = sparse_segments_.size();
  last_work_.free_knots = rotation_.num_knots() - first_free;
}

void OnlinePoseSpline::SolvePosition(std::size_t first_free) {
  // The curve is linear in its control points: one Gauss-Newton step from the current values is
  // the least-squares solution. The three coordinates share the normal matrix.
  const std::size_t m = position_.num_knots() - first_free;
  const double w_pose = 1.0 / (options_.position_sigma_m * options_.position_sigma_m);
  const double w_prior =
      1.0 / (options_.linear_acceleration_sigma_mps2 * options_.linear_acceleration_sigma_mps2);
  Eigen::MatrixXd H =
      Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(m), static_cast<Eigen::Index>(m));
  Eigen::MatrixXd g = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(m), 3);
  auto accumulate = [&](const spline::R3Spline<kK>::Jacobian& J, const Eigen::Vector3d& r,
                        double w) {
    for (int j = 0; j < kK; ++j) {
      const std::size_t a = J.start_idx + static_cast<std::size_t>(j);
      if (a < first_free) continue;
      const auto ia = static_cast<Eigen::Index>(a - first_free);
      g.row(ia) += w * J.weight[j] * r.transpose();
      for (int k = 0; k < kK; ++k) {
        const std::size_t b = J.start_idx + static_cast<std::size_t>(k);
        if (b < first_free) continue;
        H(ia, static_cast<Eigen::Index>(b - first_free)) += w * J.weight[j] * J.weight[k];
      }
    }
  };
  spline::R3Spline<kK>::Jacobian J;
  for (const RecentPose& pose : recent_) {
    const Eigen::Vector3d predicted = position_.Value(pose.stamp, &J);
    if (J.start_idx + kK - 1 < first_free) continue;
    accumulate(J, predicted - pose.p_wc, w_pose);
  }
  const spline::KnotGrid& grid = position_.grid();
  for (const std::size_t segment : sparse_segments_) {
    const Timestamp mid = grid.KnotTime(segment) + Duration(grid.dt_ns() / 2);
    const Eigen::Vector3d acceleration = position_.SecondDerivative(mid, &J);
    accumulate(J, acceleration, w_prior);
  }
  H.diagonal().array() += kDamping;
  const Eigen::MatrixXd step = H.ldlt().solve(-g);
  if (!step.allFinite()) return;
  for (std::size_t a = 0; a < m; ++a) {
    const std::size_t i = first_free + a;
    position_.SetKnot(i, position_.knot(i) + step.row(static_cast<Eigen::Index>(a)).transpose());
  }
}

int OnlinePoseSpline::SolveRotation(std::size_t first_free, int max_iterations) {
  // Residual per pose r = Log(R_meas^T R(t)) / sigma (the batch fit's). A left perturbation delta
  // of R(t) gives Log(R_meas^T R Exp(R^T delta)) ~ r + J_r^-1(r) R^T delta, and delta responds to
  // control point i's left perturbation psi_i through So3Spline's Jacobian.
  const std::size_t m = rotation_.num_knots() - first_free;
  const auto size = static_cast<Eigen::Index>(3 * m);
  const double w_pose = 1.0 / (options_.rotation_sigma_rad * options_.rotation_sigma_rad);
  const double w_prior = 1.0 / (options_.angular_acceleration_sigma_radps2 *
                                options_.angular_acceleration_sigma_radps2);
  Eigen::MatrixXd H(size, size);
  Eigen::VectorXd g(size);
  std::array<Eigen::Matrix3d, kK> A;
  auto accumulate = [&](std::size_t start_idx, const Eigen::Vector3d& r, double w) {
    for (int j = 0; j < kK; ++j) {
      const std::size_t a = start_idx + static_cast<std::size_t>(j);
      if (a < first_free) continue;
      const auto ia = static_cast<Eigen::Index>(3 * (a - first_free));
      g.segment<3>(ia) += w * A[j].transpose() * r;
      for (int k = 0; k < kK; ++k) {
        const std::size_t b = start_idx + static_cast<std::size_t>(k);
        if (b < first_free) continue;
        H.block<3, 3>(ia, static_cast<Eigen::Index>(3 * (b - first_free))) +=
            w * A[j].transpose() * A[k];
      }
    }
  };
  const spline::KnotGrid& grid = rotation_.grid();
  spline::So3Spline<kK>::Jacobian J;
  int iteration = 0;
  while (iteration < max_iterations) {
    ++iteration;
    H.setZero();
    g.setZero();
    for (const RecentPose& pose : recent_) {
      if (grid.Locate(pose.stamp).index + kK - 1 < first_free) continue;
      const Eigen::Matrix3d R = rotation_.Evaluate(pose.stamp, &J);
      const Eigen::Vector3d r = geometry::LogSO3<double>(pose.R_wc.transpose() * R);
      const Eigen::Matrix3d dr_ddelta =
          geometry::RightJacobianInverseSO3<double>(r) * R.transpose();
      for (int j = 0; j < kK; ++j) A[j] = dr_ddelta * J.d_d_knot[j];
      accumulate(J.start_idx, r, w_pose);
    }
    for (const std::size_t segment : sparse_segments_) {
      const Timestamp mid = grid.KnotTime(segment) + Duration(grid.dt_ns() / 2);
      const Eigen::Vector3d alpha = rotation_.AngularAcceleration(mid, &J);
      for (int j = 0; j < kK; ++j) A[j] = J.d_d_knot[j];
      accumulate(J.start_idx, alpha, w_prior);
    }
    H.diagonal().array() += kDamping;
    const Eigen::VectorXd step = H.ldlt().solve(-g);
    if (!step.allFinite()) break;
    for (std::size_t a = 0; a < m; ++a) {
      const std::size_t i = first_free + a;
      const Eigen::Vector3d psi = step.segment<3>(static_cast<Eigen::Index>(3 * a));
      rotation_.SetKnot(i, geometry::ExpSO3<double>(psi) * rotation_.knot(i));
    }
    if (step.lpNorm<Eigen::Infinity>() < 1e-9) break;
  }
  return iteration;
}

void OnlinePoseSpline::DropUnneededPoses() {
  if (!solved_) return;
  // A pose in segment j shapes control points j .. j + K - 1; once all are held it is not needed.
  const std::size_t first_free = FirstFree();
  const spline::KnotGrid& grid = rotation_.grid();
  while (!recent_.empty() && grid.Locate(recent_.front().stamp).index + kK - 1 < first_free) {
    recent_.pop_front();
  }
}

}  // namespace radcal::online
