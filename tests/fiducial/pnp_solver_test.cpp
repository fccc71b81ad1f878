// PnpSolver on projected points: exact recovery without noise, a covariance that matches the
// scatter of the estimates under Gaussian pixel noise, and the right status for each failure.
#include "radcal/fiducial/pnp_solver.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "fiducial_test_support.hpp"
#include "radcal/geometry/so3.hpp"
#include "radcal/sim/random.hpp"

namespace radcal::fiducial {
namespace {

using test::BoardPoints;
using test::LookAtBoard;
using test::PoseError;

std::vector<Eigen::Vector2d> ProjectAll(const camera::CameraModel& camera,
                                        const geometry::SE3<double>& T_wc,
                                        const std::vector<Eigen::Vector3d>& points_w) {
  std::vector<Eigen::Vector2d> pixels;
  const geometry::SE3<double> T_cw = T_wc.Inverse();
  for (const Eigen::Vector3d& p_w : points_w) {
    const std::optional<Eigen::Vector2d> uv = camera.Project(T_cw * p_w);
    EXPECT_TRUE(uv.has_value());
    pixels.push_back(uv.value_or(Eigen::Vector2d::Zero()));
  }
  return pixels;
}

class PnpSolverModels : public ::testing::TestWithParam<camera::DistortionModel> {};

// Without noise the refinement must land on the true pose to round-off, whatever the lens: any
// bias of the undistort-then-pinhole initialisation would show here.
TEST_P(PnpSolverModels, RecoversExactPoseWithoutNoise) {
  const camera::CameraModel camera = test::TestCamera(GetParam());
  const PnpSolver solver(camera, PnpOptions{});
  const std::vector<Eigen::Vector3d> points_w = BoardPoints(9, 6, 0.1);
  sim::Random rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    const geometry::SE3<double> T_wc = LookAtBoard(9, 6, 0.1, rng);
    const FiducialPose pose = solver.Solve(points_w, ProjectAll(camera, T_wc, points_w));
    ASSERT_TRUE(pose.ok()) << pose.message;
    const test::PoseErrorValues e = PoseError(pose.T_wc, T_wc);
    EXPECT_LT(e.rotation_rad, 1e-9);
    EXPECT_LT(e.translation_m, 1e-9);
    EXPECT_LT(pose.reprojection_rms_px, 1e-7);
    EXPECT_EQ(pose.point_count, points_w.size());
  }
}

INSTANTIATE_TEST_SUITE_P(Lenses, PnpSolverModels,
                         ::testing::Values(camera::DistortionModel::kNone,
                                           camera::DistortionModel::kRadialTangential,
                                           camera::DistortionModel::kEquidistant));

// Points that span three dimensions take the SQPnP path.
TEST(PnpSolver, RecoversNonPlanarTarget) {
  const camera::CameraModel camera = test::TestCamera(camera::DistortionModel::kRadialTangential);
  const PnpSolver solver(camera, PnpOptions{});
  std::vector<Eigen::Vector3d> points_w = BoardPoints(9, 6, 0.1);
  for (std::size_t i = 0; i < points_w.size(); i += 3) points_w[i].z() = -0.05 * (i % 7);
  sim::Random rng(11);
  const geometry::SE3<double> T_wc = LookAtBoard(9, 6, 0.1, rng);
  const FiducialPose pose = solver.Solve(points_w, ProjectAll(camera, T_wc, points_w));
  ASSERT_TRUE(pose.ok()) << pose.message;
  EXPECT_LT(PoseError(pose.T_wc, T_wc).translation_m, 1e-9);
}

// Under independent Gaussian pixel noise the estimate's error e = [Log(R_est R_true^T); t_est -
// t_true] is ~ N(0, P) to first order, so NEES = e^T P^-1 e averages 6 (chi^2 with 6 dof; with
// sigma^2 estimated from 2N - 6 = 102 dof the mean is 6 * 102 / 100 = 6.12). Over 400 trials the
// mean of chi^2_6 has a standard deviation of sqrt(12 / 400) = 0.17; the bound [5.4, 6.8] is four
// of them. A covariance for a right perturbation, or in T_cw, would miss this by far for rotated
// cameras. The RMS must also say sigma: E[r^T r] = sigma^2 (2N - 6).
TEST_P(PnpSolverModels, CovarianceIsConsistentWithTheErrors) {
  const camera::CameraModel camera = test::TestCamera(GetParam());
  const PnpSolver solver(camera, PnpOptions{});
  const std::vector<Eigen::Vector3d> points_w = BoardPoints(9, 6, 0.1);
  const double sigma_px = 0.2;
  sim::Random rng(21);
  const int trials = 400;
  double nees_sum = 0.0;
  double sigma2_sum = 0.0;
  for (int trial = 0; trial < trials; ++trial) {
    const geometry::SE3<double> T_wc = LookAtBoard(9, 6, 0.1, rng);
    std::vector<Eigen::Vector2d> pixels = ProjectAll(camera, T_wc, points_w);
    for (Eigen::Vector2d& uv : pixels)
      uv += Eigen::Vector2d(rng.Gaussian(sigma_px), rng.Gaussian(sigma_px));
    const FiducialPose pose = solver.Solve(points_w, pixels);
    ASSERT_TRUE(pose.ok()) << pose.message;
    nees_sum += test::Nees(pose, T_wc);
    const double n = static_cast<double>(pose.point_count);
    sigma2_sum += pose.reprojection_rms_px * pose.reprojection_rms_px * n / (2.0 * n - 6.0);
  }
  const double mean_nees = nees_sum / trials;
  EXPECT_GT(mean_nees, 5.4);
  EXPECT_LT(mean_nees, 6.8);
  // Mean of sigma^2 estimates: relative standard deviation sqrt(2 / (102 * 400)) = 0.7 %.
  EXPECT_NEAR(std::sqrt(sigma2_sum / trials), sigma_px, 0.03 * sigma_px);
}

TEST(PnpSolver, TooFewPoints) {
  const camera::CameraModel camera = test::TestCamera(camera::DistortionModel::kNone);
  PnpOptions options;
  options.min_points = 6;
  const PnpSolver solver(camera, options);
  const std::vector<Eigen::Vector3d> points_w = {
      {0, 0, 0}, {0.1, 0, 0}, {0, 0.1, 0}, {0.1, 0.1, 0}, {0.2, 0.1, 0}};
  sim::Random rng(3);
  const geometry::SE3<double> T_wc = LookAtBoard(3, 2, 0.1, rng);
  const FiducialPose pose = solver.Solve(points_w, ProjectAll(camera, T_wc, points_w));
  EXPECT_EQ(pose.status, FiducialStatus::kTooFewPoints);
  EXPECT_NE(pose.message.find("5 usable correspondences"), std::string::npos) << pose.message;
}

// Swapping two corners is a wrong correspondence: a pose is found but its residual fails the gate.
TEST(PnpSolver, WrongCorrespondenceIsResidualTooLarge) {
  const camera::CameraModel camera = test::TestCamera(camera::DistortionModel::kNone);
  const PnpSolver solver(camera, PnpOptions{});
  const std::vector<Eigen::Vector3d> points_w = BoardPoints(9, 6, 0.1);
  sim::Random rng(5);
  const geometry::SE3<double> T_wc = LookAtBoard(9, 6, 0.1, rng);
  std::vector<Eigen::Vector2d> pixels = ProjectAll(camera, T_wc, points_w);
  std::swap(pixels[0], pixels[53]);
  const FiducialPose pose = solver.Solve(points_w, pixels);
  EXPECT_EQ(pose.status, FiducialStatus::kResidualTooLarge);
  EXPECT_GT(pose.reprojection_rms_px, 1.0);
  EXPECT_FALSE(pose.message.empty());
}

// Collinear points leave the rotation about their line unobserved.
TEST(PnpSolver, CollinearPointsFail) {
  const camera::CameraModel camera = test::TestCamera(camera::DistortionModel::kNone);
  const PnpSolver solver(camera, PnpOptions{});
  std::vector<Eigen::Vector3d> points_w;
  for (int i = 0; i < 8; ++i) points_w.emplace_back(0.1 * i, 0.0, 0.0);
  geometry::SE3<double> T_wc;
  T_wc.t = Eigen::Vector3d(0.35, 0.0, -2.0);
  const FiducialPose pose = solver.Solve(points_w, ProjectAll(camera, T_wc, points_w));
  EXPECT_EQ(pose.status, FiducialStatus::kPnpFailed) << pose.message;
}

TEST(PnpSolver, NonFinitePixelsAreLeftOut) {
  const camera::CameraModel camera = test::TestCamera(camera::DistortionModel::kNone);
  const PnpSolver solver(camera, PnpOptions{});
  const std::vector<Eigen::Vector3d> points_w = BoardPoints(9, 6, 0.1);
  sim::Random rng(9);
  const geometry::SE3<double> T_wc = LookAtBoard(9, 6, 0.1, rng);
  std::vector<Eigen::Vector2d> pixels = ProjectAll(camera, T_wc, points_w);
  pixels[4] = Eigen::Vector2d(std::nan(""), 1.0);
  const FiducialPose pose = solver.Solve(points_w, pixels);
  ASSERT_TRUE(pose.ok()) << pose.message;
  EXPECT_EQ(pose.point_count, points_w.size() - 1);
}

TEST(PnpOptions, Validation) {
  std::string error;
  EXPECT_TRUE(PnpOptions{}.IsValid(&error));
  PnpOptions options;
  options.min_points = 3;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("min_points"), std::string::npos);
  options = PnpOptions{};
  options.max_reprojection_rms_px = 0.0;
  EXPECT_FALSE(options.IsValid(&error));
  options = PnpOptions{};
  options.max_iterations = 0;
  EXPECT_FALSE(options.IsValid(&error));
}

TEST(FiducialStatus, WordsRoundTrip) {
  for (const FiducialStatus status :
       {FiducialStatus::kOk, FiducialStatus::kInvalidImage, FiducialStatus::kNotFound,
        FiducialStatus::kTooFewPoints, FiducialStatus::kPnpFailed,
        FiducialStatus::kResidualTooLarge}) {
    EXPECT_EQ(FiducialStatusFromString(ToString(status)), status);
  }
  EXPECT_STREQ(ToString(FiducialStatus::kResidualTooLarge), "residual_too_large");
  EXPECT_FALSE(FiducialStatusFromString("OK").has_value());
}

}  // namespace
}  // namespace radcal::fiducial
