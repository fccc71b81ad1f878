#include "radcal/fiducial/pnp_solver.hpp"

#include <Eigen/Eigenvalues>
#include <cassert>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <optional>
#include <utility>
#include <vector>

#include "radcal/core/result.hpp"
#include "radcal/geometry/so3.hpp"

namespace radcal::fiducial {
namespace {

using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

FiducialPose NoPose(FiducialStatus status, std::string message) {
  FiducialPose pose;
  pose.status = status;
  pose.message = std::move(message);
  return pose;
}

// The points span a plane when the smallest singular value of their centred cloud is negligible
// next to the largest: 1e-9 is far below any manufacturing tolerance and far above round-off.
bool IsPlanar(const std::vector<Eigen::Vector3d>& points_w) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : points_w) mean += p;
  mean /= static_cast<double>(points_w.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& p : points_w) scatter += (p - mean) * (p - mean).transpose();
  const Eigen::Vector3d eigenvalues =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(scatter, Eigen::EigenvaluesOnly)
          .eigenvalues();  // ascending
  return eigenvalues[0] <= 1e-18 * eigenvalues[2];
}

geometry::SE3<double> PoseFromOpenCv(const cv::Mat& rvec, const cv::Mat& tvec) {
  cv::Matx33d R_cw_cv;
  cv::Rodrigues(rvec, R_cw_cv);
  geometry::SE3<double> T_cw;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) T_cw.R(r, c) = R_cw_cv(r, c);
    T_cw.t[r] = tvec.at<double>(r);
  }
  return T_cw.Inverse();
}

// Reprojection residuals r = Project(T_wc^-1 p_w) - pixel (2N) and, if J is given, their Jacobian
// with respect to [d_phi; d_t] (R_wc <- Exp(d_phi) R_wc, t_wc <- t_wc + d_t). With
// p_c = R_wc^T (p_w - t_wc):
//   d p_c / d d_phi = R_wc^T Hat(p_w - t_wc),   d p_c / d d_t = -R_wc^T.
// False if a point is not in front of the camera.
class ReprojectionProblem {
 public:
  ReprojectionProblem(const camera::CameraModel& camera,
                      const std::vector<Eigen::Vector3d>& points_w,
                      const std::vector<Eigen::Vector2d>& pixels_px)
      : camera_(camera), points_w_(points_w), pixels_px_(pixels_px) {}

  bool Evaluate(const geometry::SE3<double>& T_wc, Eigen::VectorXd* residuals,
                Eigen::MatrixXd* jacobian) const {
    const std::size_t n = points_w_.size();
    residuals->resize(static_cast<Eigen::Index>(2 * n));
    if (jacobian) jacobian->resize(static_cast<Eigen::Index>(2 * n), 6);
    const Eigen::Matrix3d R_cw = T_wc.R.transpose();
    for (std::size_t i = 0; i < n; ++i) {
      const Eigen::Vector3d d_w = points_w_[i] - T_wc.t;
      const Eigen::Vector3d p_c = R_cw * d_w;
      const std::optional<Eigen::Vector2d> uv = camera_.Project(p_c);
      if (!uv) return false;
      const auto row = static_cast<Eigen::Index>(2 * i);
      residuals->segment<2>(row) = *uv - pixels_px_[i];
      if (!jacobian) continue;
      Eigen::Matrix<double, 2, 3> duv_dpc;
      const double h = 1e-6 * p_c.norm();
      for (int k = 0; k < 3; ++k) {
        Eigen::Vector3d step = Eigen::Vector3d::Zero();
        step[k] = h;
        const std::optional<Eigen::Vector2d> plus = camera_.Project(p_c + step);
        const std::optional<Eigen::Vector2d> minus = camera_.Project(p_c - step);
        if (!plus || !minus) return false;
        duv_dpc.col(k) = (*plus - *minus) / (2.0 * h);
      }
      jacobian->block<2, 3>(row, 0) = duv_dpc * R_cw * geometry::Hat<double>(d_w);
      jacobian->block<2, 3>(row, 3) = -duv_dpc * R_cw;
    }
    return residuals->allFinite() && (!jacobian || jacobian->allFinite());
  }

 private:
  const camera::CameraModel& camera_;
  const std::vector<Eigen::Vector3d>& points_w_;
  const std::vector<Eigen::Vector2d>& pixels_px_;
};

geometry::SE3<double> Perturb(const geometry::SE3<double>& T_wc, const Vector6d& delta) {
  geometry::SE3<double> out;
  out.R = geometry::ExpSO3<double>(delta.head<3>()) * T_wc.R;
  out.t = T_wc.t + delta.tail<3>();
  return out;
}

struct Refined {
  geometry::SE3<double> T_wc;
  double cost = 0.0;  // r^T r [px^2]
};

// Levenberg-Marquardt with Marquardt's diagonal scaling; nullopt if the start is not valid.
std::optional<Refined> Refine(const ReprojectionProblem& problem, geometry::SE3<double> T_wc,
                              int max_iterations) {
  Eigen::VectorXd r;
  Eigen::MatrixXd J;
  if (!problem.Evaluate(T_wc, &r, &J)) return std::nullopt;
  double cost = r.squaredNorm();
  double lambda = 1e-4;
  Eigen::VectorXd r_new;
  for (int iteration = 0; iteration < max_iterations; ++iteration) {
    const Matrix6d H = J.transpose() * J;
    const Vector6d g = J.transpose() * r;
    Matrix6d A = H;
    A.diagonal() += lambda * H.diagonal();
    const Vector6d delta = A.ldlt().solve(-g);
    if (!delta.allFinite()) return std::nullopt;
    const geometry::SE3<double> candidate = Perturb(T_wc, delta);
    if (problem.Evaluate(candidate, &r_new, nullptr) && r_new.squaredNorm() < cost) {
      const double decrease = cost - r_new.squaredNorm();
      T_wc = candidate;
      if (!problem.Evaluate(T_wc, &r, &J)) return std::nullopt;
      cost = r.squaredNorm();
      lambda = std::max(lambda * 0.1, 1e-12);
      // Converged when a step changes the cost by less than 1e-12 of itself (well below the
      // 1e-6 px^2 that any pixel noise level could resolve) or moves the pose by ~1e-12.
      if (decrease <= 1e-12 * cost || delta.norm() < 1e-12) break;
    } else {
      lambda *= 10.0;
      if (lambda > 1e8) break;  // no descent left: at the minimum to round-off
    }
  }
  return Refined{T_wc, cost};
}

}  // namespace

bool PnpOptions::IsValid(std::string* error) const {
  if (min_points < 4) return Fail(error, "pnp.min_points must be at least 4");
  if (!(max_reprojection_rms_px > 0.0) || !std::isfinite(max_reprojection_rms_px)) {
    return Fail(error, "pnp.max_reprojection_rms_px must be finite and > 0");
  }
  if (max_iterations < 1) return Fail(error, "pnp.max_iterations must be at least 1");
  return true;
}

PnpSolver::PnpSolver(const camera::CameraModel& camera, const PnpOptions& options)
    : camera_(camera), options_(options) {
  assert(options_.IsValid(nullptr));
  assert(camera_.IsValid(nullptr));
}

FiducialPose PnpSolver::Solve(std::span<const Eigen::Vector3d> points_w,
                              std::span<const Eigen::Vector2d> pixels_px) const {
  assert(points_w.size() == pixels_px.size());
  std::vector<Eigen::Vector3d> used_points_w;
  std::vector<Eigen::Vector2d> used_pixels_px;
  std::vector<cv::Point3d> object_points;
  std::vector<cv::Point2d> normalised_points;
  used_points_w.reserve(points_w.size());
  used_pixels_px.reserve(points_w.size());
  for (std::size_t i = 0; i < points_w.size(); ++i) {
    if (!points_w[i].allFinite() || !pixels_px[i].allFinite()) continue;
    const std::optional<Eigen::Vector2d> x = camera_.Undistort(pixels_px[i]);
    if (!x) continue;
    used_points_w.push_back(points_w[i]);
    used_pixels_px.push_back(pixels_px[i]);
    object_points.emplace_back(points_w[i].x(), points_w[i].y(), points_w[i].z());
    normalised_points.emplace_back(x->x(), x->y());
  }
  const std::size_t n = used_points_w.size();
  if (n < options_.min_points) {
    return NoPose(FiducialStatus::kTooFewPoints,
                  std::to_string(n) + " usable correspondences (of " +
                      std::to_string(points_w.size()) + "), at least " +
                      std::to_string(options_.min_points) + " needed");
  }

  // Normalised coordinates: the camera matrix is the identity and there is no distortion left.
  const cv::Matx33d identity = cv::Matx33d::eye();
  const cv::Mat no_distortion;
  std::vector<cv::Mat> rvecs;
  std::vector<cv::Mat> tvecs;
  const int method = IsPlanar(used_points_w) ? cv::SOLVEPNP_IPPE : cv::SOLVEPNP_SQPNP;
  int solutions = 0;
  try {
    solutions = cv::solvePnPGeneric(object_points, normalised_points, identity, no_distortion,
                                    rvecs, tvecs, false, static_cast<cv::SolvePnPMethod>(method));
  } catch (const cv::Exception& e) {
    // OpenCV asserts on degenerate input (all points collinear, ...): that is a failed solve.
    return NoPose(FiducialStatus::kPnpFailed,
                  std::string("the initial PnP solve rejected the points: ") + e.what());
  }
  const ReprojectionProblem problem(camera_, used_points_w, used_pixels_px);
  std::optional<Refined> best;
  for (int k = 0; k < solutions; ++k) {
    const geometry::SE3<double> T_wc =
        PoseFromOpenCv(rvecs[static_cast<std::size_t>(k)], tvecs[static_cast<std::size_t>(k)]);
    if (!T_wc.R.allFinite() || !T_wc.t.allFinite()) continue;
    const std::optional<Refined> refined = Refine(problem, T_wc, options_.max_iterations);
    if (refined && (!best || refined->cost < best->cost)) best = refined;
  }
  if (!best) {
    return NoPose(FiducialStatus::kPnpFailed,
                  std::to_string(solutions) + " initial PnP solutions from " + std::to_string(n) +
                      " points, none with every point in front of the camera");
  }

  Eigen::VectorXd r;
  Eigen::MatrixXd J;
  if (!problem.Evaluate(best->T_wc, &r, &J)) {
    return NoPose(FiducialStatus::kPnpFailed, "the refined pose puts a point behind the camera");
  }
  FiducialPose pose;
  pose.T_wc = best->T_wc;
  pose.point_count = n;
  const double cost = r.squaredNorm();
  pose.reprojection_rms_px = std::sqrt(cost / static_cast<double>(n));

  const Matrix6d H = J.transpose() * J;
  const Eigen::SelfAdjointEigenSolver<Matrix6d> eigen(H);
  const Eigen::Matrix<double, 6, 1> eigenvalues = eigen.eigenvalues();  // ascending
  // H mixes rad and m, so its eigenvalues differ by the squared target distance; 1e-12 of the
  // largest is still far above round-off and flags a genuinely unobserved direction.
  if (eigen.info() != Eigen::Success || !(eigenvalues[0] > 1e-12 * eigenvalues[5])) {
    pose.status = FiducialStatus::kPnpFailed;
    pose.message = "the points do not constrain all six pose directions (information eigenvalue " +
                   std::to_string(eigenvalues[0]) + " of " + std::to_string(eigenvalues[5]) + ")";
    pose.T_wc = geometry::SE3<double>::Identity();
    return pose;
  }
  if (pose.reprojection_rms_px > options_.max_reprojection_rms_px) {
    pose.status = FiducialStatus::kResidualTooLarge;
    pose.message = "reprojection RMS " + std::to_string(pose.reprojection_rms_px) + " px over " +
                   std::to_string(n) + " points exceeds the gate of " +
                   std::to_string(options_.max_reprojection_rms_px) + " px";
    pose.T_wc = geometry::SE3<double>::Identity();
    return pose;
  }
  const double sigma2_px2 = cost / static_cast<double>(2 * n - 6);
  pose.covariance = sigma2_px2 * eigen.eigenvectors() * eigenvalues.cwiseInverse().asDiagonal() *
                    eigen.eigenvectors().transpose();
  pose.status = FiducialStatus::kOk;
  return pose;
}

}  // namespace radcal::fiducial
