// The Doppler residual's correction for angle noise (residual_doppler.hpp): the compressed block
// still has the corrected cost, gradient and Gauss-Newton matrix, and on a fast frame whose
// detections' angles are noisy the corrected fit is unbiased where least squares is not.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "doppler_block.hpp"
#include "radcal/calib/residual_doppler.hpp"
#include "radcal/radar/direction_noise.hpp"

namespace radcal::calib {
namespace {

using testing::DopplerBlock;

// The block at v; a refusal fails the test.
DopplerBlock Evaluate(const DopplerResidual& model, const Eigen::Vector3d& v) {
  const std::optional<DopplerBlock> block = testing::EvaluateDopplerBlock(model, v);
  EXPECT_TRUE(block.has_value());
  return block.value_or(DopplerBlock{Eigen::Vector4d::Zero(), Eigen::Matrix<double, 4, 3>::Zero()});
}

std::string Format(const Eigen::Vector3d& v) {
  char buffer[96];
  std::snprintf(buffer, sizeof(buffer), "(%.4f, %.4f, %.4f)", v.x(), v.y(), v.z());
  return buffer;
}

Eigen::Vector3d Direction(double azimuth, double elevation) {
  return {std::cos(elevation) * std::sin(azimuth), std::cos(elevation) * std::cos(azimuth),
          std::sin(elevation)};
}

// One frame of a car-mounted radar: ground and low clutter below the boresight, every angle noisy.
// Whitened, as the batch does, by the frame's typical spread (the median one at v_true).
DopplerResidual Frame(std::mt19937& rng, const Eigen::Vector3d& v_true,
                      const radar::DetectionNoise& noise) {
  std::uniform_real_distribution<double> azimuth(-1.0, 1.0), elevation(-0.35, 0.05);
  std::normal_distribution<double> gaussian(0.0, 1.0);
  DopplerResidual model;
  std::vector<double> spreads;
  for (int i = 0; i < 60; ++i) {
    const double a = azimuth(rng), e = elevation(rng);
    const Eigen::Vector3d u = Direction(a, e);
    model.directions.push_back(Direction(a + noise.azimuth_sigma_rad * gaussian(rng),
                                         e + noise.elevation_sigma_rad * gaussian(rng)));
    model.doppler_mps.push_back(-u.dot(v_true) + noise.doppler_sigma_mps * gaussian(rng));
    spreads.push_back(std::sqrt(radar::DopplerResidualVariance(u, v_true, noise)));
  }
  std::nth_element(spreads.begin(), spreads.begin() + 30, spreads.end());
  model.sigma_mps = spreads[30];
  return model;
}

// Gauss-Newton on the block alone: v <- v - (J^T J)^-1 J^T y.
Eigen::Vector3d Fit(const DopplerResidual& model, Eigen::Vector3d v) {
  for (int iteration = 0; iteration < 20; ++iteration) {
    const DopplerBlock b = Evaluate(model, v);
    const Eigen::Vector3d step = (b.J.transpose() * b.J).ldlt().solve(b.J.transpose() * b.y);
    v -= step;
    if (step.norm() < 1e-12) break;
  }
  return v;
}

TEST(DopplerAngleCorrectionTest, CompressionKeepsTheCorrectedCostGradientAndGaussNewtonMatrix) {
  std::mt19937 rng(11);
  const Eigen::Vector3d v_true(0.4, 6.0, -0.2);
  const radar::DetectionNoise noise{0.05, 0.02, 0.03};
  DopplerResidual model = Frame(rng, v_true, noise);
  model.CorrectForAngleNoise(noise, v_true + Eigen::Vector3d(0.02, -0.05, 0.01));
  const Eigen::Matrix3d S = model.angle_correction;
  ASSERT_GT(S.norm(), 0.0);
  const Eigen::Vector3d v = v_true + Eigen::Vector3d(0.03, 0.04, -0.02);
  const DopplerBlock b = Evaluate(model, v);
  // The N robustified rows at v, and their Jacobian with respect to v.
  double rows_cost = 0.0;
  Eigen::Vector3d rows_gradient = Eigen::Vector3d::Zero();
  Eigen::Matrix3d rows_gauss_newton = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < model.size(); ++i) {
    const double r = (model.doppler_mps[i] + model.directions[i].dot(v)) / model.sigma_mps;
    const double f = CauchyRobustResidual(r, model.cauchy_sigmas);
    const Eigen::Vector3d m =
        CauchyRobustDerivative(r, model.cauchy_sigmas) / model.sigma_mps * model.directions[i];
    rows_cost += f * f;
    rows_gradient += f * m;
    rows_gauss_newton += m * m.transpose();
  }
  const double cost = rows_cost - v.dot(S * v) + model.angle_correction_offset;
  EXPECT_NEAR(b.y.squaredNorm(), cost, 1e-9 * cost);
  const Eigen::Vector3d gradient = rows_gradient - S * v;
  EXPECT_LE((b.J.transpose() * b.y - gradient).norm(), 1e-9 * gradient.norm());
  const Eigen::Matrix3d gauss_newton = rows_gauss_newton - S;
  EXPECT_LE((b.J.transpose() * b.J - gauss_newton).norm(), 1e-9 * gauss_newton.norm());
}

TEST(DopplerAngleCorrectionTest, RemovesTheBiasOfNoisyDirectionsOnAFastFrame) {
  std::mt19937 rng(5);
  const Eigen::Vector3d v_true(0.4, 6.0, -0.2);
  const radar::DetectionNoise noise{0.05, 0.02, 0.04};
  constexpr int kFrames = 400;
  Eigen::Vector3d sum_plain = Eigen::Vector3d::Zero(), sum_corrected = Eigen::Vector3d::Zero();
  Eigen::Vector3d sum_sq_corrected = Eigen::Vector3d::Zero();
  for (int frame = 0; frame < kFrames; ++frame) {
    DopplerResidual model = Frame(rng, v_true, noise);
    const Eigen::Vector3d plain = Fit(model, v_true);
    model.CorrectForAngleNoise(noise, plain);
    ASSERT_GT(model.angle_correction.norm(), 0.0);
    const Eigen::Vector3d corrected = Fit(model, plain);
    sum_plain += plain;
    sum_corrected += corrected;
    sum_sq_corrected += (corrected - v_true).cwiseAbs2();
  }
  const Eigen::Vector3d bias_plain = sum_plain / kFrames - v_true;
  const Eigen::Vector3d bias_corrected = sum_corrected / kFrames - v_true;
  const Eigen::Vector3d standard_error = (sum_sq_corrected / kFrames / kFrames).cwiseSqrt();
  std::printf("bias plain %s, corrected %s, standard error %s\n", Format(bias_plain).c_str(),
              Format(bias_corrected).c_str(), Format(standard_error).c_str());
  // Least squares is visibly biased (the test could fail on a model without the correction) ...
  EXPECT_GT((bias_plain.array() / standard_error.array()).abs().maxCoeff(), 6.0)
      << bias_plain.transpose() << " / " << standard_error.transpose();
  // ... and the corrected fit is not.
  for (int k = 0; k < 3; ++k) {
    EXPECT_LE(std::abs(bias_corrected[k]), 3.0 * standard_error[k])
        << k << ": " << bias_corrected.transpose() << " / " << standard_error.transpose();
  }
}

TEST(DopplerAngleCorrectionTest, IsLeftOffWhenItWouldTakeMostOfTheInformation) {
  std::mt19937 rng(2);
  DopplerResidual model = Frame(rng, Eigen::Vector3d(0.0, 5.0, 0.0), {0.05, 0.0, 0.0});
  model.directions.resize(4);
  model.doppler_mps.resize(4);
  // Angle noise of 30 deg on four detections: the correction would exceed half the information.
  model.CorrectForAngleNoise({0.05, 0.5, 0.5}, Eigen::Vector3d(0.0, 5.0, 0.0));
  EXPECT_EQ(model.angle_correction, Eigen::Matrix3d::Zero());
  EXPECT_EQ(model.angle_correction_offset, 0.0);
}

}  // namespace
}  // namespace radcal::calib
