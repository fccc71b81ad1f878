// The radar residuals on the camera spline: the velocity model against the simulator's exact
// kinematics, the span adapter's Jacobians against central differences (including tau moving the
// evaluation across a segment boundary), the Doppler compression against the N-row form it
// replaces, and the small pieces (Cauchy transform, extrinsic prior, rotation manifold).
#include "radcal/calib/residual_radar_span.hpp"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <chrono>
#include <cmath>
#include <memory>
#include <optional>
#include <random>
#include <vector>

#include "doppler_block.hpp"
#include "radcal/calib/batch_rotation_manifold.hpp"
#include "radcal/calib/residual_doppler.hpp"
#include "radcal/calib/residual_ego_velocity.hpp"
#include "radcal/calib/residual_extrinsic_prior.hpp"
#include "radcal/geometry/quaternion.hpp"
#include "radcal/geometry/so3.hpp"
#include "radcal/sim/scenario.hpp"

namespace radcal::calib {
namespace {

using Helper = spline::CeresSplineHelper<4>;

// v_r = R_cr^T (s v_c + omega_c x t_cr) with v_c in camera units: checked against the radar state
// the simulator integrates on its own (AttachedFrameState), for a rig of unknown scale.
TEST(PredictRadarVelocityTest, MatchesSimulatorTruthWithScale) {
  sim::ScenarioOptions options =
      sim::ScenarioOptions::ForProfile(sim::TrajectoryProfile::kAgile, 3);
  options.duration_s = 5.0;
  options.metric = false;
  options.scale = 2.5;
  options.mounting.kind = sim::MountingKind::kArbitrary;
  const sim::Scenario scenario = sim::GenerateScenario(options);
  const double s = scenario.truth.scale;
  const Eigen::Quaterniond q_cr(scenario.truth.T_cr.R);
  for (int i = 0; i < 20; ++i) {
    const Timestamp t = scenario.rig.start() + std::chrono::milliseconds(200 * i + 7);
    const sim::KinematicState camera = scenario.rig.CameraState(t);
    CameraMotion<double> motion;
    motion.R_wc = camera.T_sx.R;
    motion.omega_c = camera.omega_x_radps;
    motion.v_c = camera.VelocityInBody() / s;  // camera units: metric / s
    const Eigen::Vector3d v_r =
        PredictRadarVelocity(q_cr.coeffs().data(), scenario.truth.T_cr.t.data(), &s, motion);
    const Eigen::Vector3d truth = scenario.rig.RadarState(t).VelocityInBody();
    // Both sides are closed forms of the same motion: agreement to round-off.
    EXPECT_LT((v_r - truth).norm(), 1e-9 * (1.0 + truth.norm())) << "t index " << i;
  }
}

// A random span of control points around a smooth motion, and the calibration blocks.
struct SpanFixture {
  static constexpr int kKnots = 9;
  Helper helper{Timestamp(1'000'000'000), std::chrono::milliseconds(100), kKnots};
  std::vector<std::array<double, 4>> q;
  std::vector<std::array<double, 3>> p;
  std::array<double, 4> q_cr{};
  std::array<double, 3> t_cr{0.1, -0.05, 0.2};
  double tau = 0.0;
  double scale = 1.7;

  explicit SpanFixture(unsigned seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> n(0.0, 1.0);
    Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
    Eigen::Vector3d pos = Eigen::Vector3d::Zero();
    for (int i = 0; i < kKnots; ++i) {
      R = R * geometry::ExpSO3<double>(Eigen::Vector3d(0.2 * n(rng), 0.2 * n(rng), 0.2 * n(rng)));
      pos += Eigen::Vector3d(0.1 * n(rng), 0.1 * n(rng), 0.1 * n(rng));
      const Eigen::Quaterniond qi(R);
      q.push_back({qi.x(), qi.y(), qi.z(), qi.w()});
      p.push_back({pos.x(), pos.y(), pos.z()});
    }
    const Eigen::Quaterniond qc(
        geometry::ExpSO3<double>(Eigen::Vector3d(0.3 * n(rng), 2.0 * n(rng), 0.5 * n(rng))));
    q_cr = {qc.x(), qc.y(), qc.z(), qc.w()};
  }

  std::vector<double*> Blocks() {
    std::vector<double*> blocks;
    for (auto& b : q) blocks.push_back(b.data());
    for (auto& b : p) blocks.push_back(b.data());
    blocks.insert(blocks.end(), {q_cr.data(), t_cr.data(), &tau, &scale});
    return blocks;
  }
};

// Checks every Jacobian block of `cost` at the fixture's parameters against central differences
// in the ambient coordinates. Tolerance: the residuals are smooth of order 1 to 1e2 (inverse knot
// spacing); with h = 1e-6 the truncation (h^2 f''') and rounding (eps f / h) errors are both
// below 1e-6 relative to the largest analytic entry.
void ExpectJacobiansMatch(const ceres::CostFunction& cost, SpanFixture* fixture) {
  std::vector<double*> blocks = fixture->Blocks();
  const int m = cost.num_residuals();
  const std::vector<int32_t>& sizes = cost.parameter_block_sizes();
  std::vector<std::vector<double>> jac(sizes.size());
  std::vector<double*> jac_ptr(sizes.size());
  for (std::size_t b = 0; b < sizes.size(); ++b) {
    jac[b].assign(static_cast<std::size_t>(m * sizes[b]), 0.0);
    jac_ptr[b] = jac[b].data();
  }
  std::vector<double> r(static_cast<std::size_t>(m));
  ASSERT_TRUE(cost.Evaluate(blocks.data(), r.data(), jac_ptr.data()));
  std::vector<double> r_plain(static_cast<std::size_t>(m));
  ASSERT_TRUE(cost.Evaluate(blocks.data(), r_plain.data(), nullptr));
  for (int i = 0; i < m; ++i) EXPECT_NEAR(r[i], r_plain[i], 1e-12 * (1.0 + std::abs(r[i])));

  double scale = 1.0;
  for (const auto& j : jac) {
    for (double v : j) scale = std::max(scale, std::abs(v));
  }
  const double h = 1e-6;
  std::vector<double> rp(static_cast<std::size_t>(m)), rm(static_cast<std::size_t>(m));
  for (std::size_t b = 0; b < sizes.size(); ++b) {
    for (int k = 0; k < sizes[b]; ++k) {
      const double saved = blocks[b][k];
      blocks[b][k] = saved + h;
      ASSERT_TRUE(cost.Evaluate(blocks.data(), rp.data(), nullptr));
      blocks[b][k] = saved - h;
      ASSERT_TRUE(cost.Evaluate(blocks.data(), rm.data(), nullptr));
      blocks[b][k] = saved;
      for (int i = 0; i < m; ++i) {
        const double numeric =
            (rp[static_cast<std::size_t>(i)] - rm[static_cast<std::size_t>(i)]) / (2.0 * h);
        EXPECT_NEAR(jac[b][static_cast<std::size_t>(i * sizes[b] + k)], numeric, 1e-6 * scale)
            << "block " << b << " coordinate " << k << " residual " << i;
      }
    }
  }
}

radar::EgoVelocityResult MakeEstimate() {
  radar::EgoVelocityResult estimate;
  estimate.status = radar::EgoVelocityStatus::kOk;
  estimate.v_r_mps = Eigen::Vector3d(0.3, -1.1, 0.2);
  estimate.covariance_v_r << 4e-4, 1e-4, 0.0, 1e-4, 9e-4, 2e-4, 0.0, 2e-4, 2.5e-3;
  return estimate;
}

DopplerResidual MakeDopplerModel(unsigned seed, const Eigen::Vector3d& v_r) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> az(-1.0, 1.0), el(-0.3, 0.3);
  std::normal_distribution<double> noise(0.0, 0.05);
  DopplerResidual model;
  model.sigma_mps = 0.05;
  model.cauchy_sigmas = 2.0;
  for (int i = 0; i < 30; ++i) {
    const double a = az(rng), e = el(rng);
    const Eigen::Vector3d u(std::sin(a) * std::cos(e), std::cos(a) * std::cos(e), std::sin(e));
    model.directions.push_back(u);
    // Every fifth detection is an outlier far outside the Cauchy scale.
    model.doppler_mps.push_back(-u.dot(v_r) + noise(rng) + (i % 5 == 0 ? 0.8 : 0.0));
  }
  return model;
}

TEST(RadarSpanCostFunctionTest, EgoVelocityJacobiansMatchCentralDifferences) {
  for (double tau : {0.0, 0.0371, -0.149}) {
    SpanFixture fixture(11);
    fixture.tau = tau;
    const Timestamp stamp = fixture.helper.grid().t0() + std::chrono::milliseconds(430);
    std::unique_ptr<ceres::CostFunction> cost(
        EgoVelocityResidual::Create(MakeEstimate(), stamp, fixture.helper));
    ASSERT_NE(cost, nullptr);
    ExpectJacobiansMatch(*cost, &fixture);
  }
}

// The Doppler block's Jacobian is not the derivative of its 4 numbers (residual_doppler.hpp), but
// through the span adapter its J^T r and J^T J must be those of the N robustified rows, whose
// Jacobian is taken here by central differences of the rows themselves.
TEST(RadarSpanCostFunctionTest, DopplerNormalEquationsMatchTheRowsThroughTheSpline) {
  SpanFixture fixture(12);
  fixture.tau = 0.021;
  const Timestamp stamp = fixture.helper.grid().t0() + std::chrono::milliseconds(351);
  const DopplerResidual model = MakeDopplerModel(5, Eigen::Vector3d(0.5, 1.0, -0.1));
  std::unique_ptr<ceres::CostFunction> cost(DopplerResidual::Create(model, stamp, fixture.helper));
  const auto* span = static_cast<const RadarSpanCostFunction<DopplerResidual>*>(cost.get());
  std::vector<double*> blocks = fixture.Blocks();
  const std::vector<int32_t>& sizes = cost->parameter_block_sizes();
  std::vector<Eigen::Index> first_column;
  Eigen::Index total = 0;
  for (int32_t size : sizes) {
    first_column.push_back(total);
    total += size;
  }
  std::vector<std::vector<double>> jac(sizes.size());
  std::vector<double*> jac_ptr(sizes.size());
  for (std::size_t b = 0; b < sizes.size(); ++b) {
    jac[b].assign(static_cast<std::size_t>(4 * sizes[b]), 0.0);
    jac_ptr[b] = jac[b].data();
  }
  Eigen::Vector4d y;
  ASSERT_TRUE(cost->Evaluate(blocks.data(), y.data(), jac_ptr.data()));
  Eigen::MatrixXd J(4, total);
  for (std::size_t b = 0; b < sizes.size(); ++b) {
    for (int i = 0; i < 4; ++i) {
      for (int k = 0; k < sizes[b]; ++k) {
        J(i, first_column[b] + k) = jac[b][static_cast<std::size_t>(i * sizes[b] + k)];
      }
    }
  }
  // The rows f_i as a function of all parameters, by way of the adapter's motion.
  const int n = SpanFixture::kKnots;
  auto rows = [&](std::vector<double*>& p) {
    CameraMotion<double> motion;
    EXPECT_TRUE(span->Motion(p.data(), &motion));
    const Eigen::Vector3d v =
        PredictRadarVelocity<double>(p[2 * n], p[2 * n + 1], p[2 * n + 3], motion);
    const Eigen::VectorXd e = model.RawResiduals(v) / model.sigma_mps;
    Eigen::VectorXd f(e.size());
    for (Eigen::Index i = 0; i < e.size(); ++i) {
      f[i] = CauchyRobustResidual(e[i], model.cauchy_sigmas);
    }
    return f;
  };
  const Eigen::VectorXd f = rows(blocks);
  Eigen::MatrixXd F(f.size(), total);
  const double h = 1e-6;
  for (std::size_t b = 0; b < sizes.size(); ++b) {
    for (int k = 0; k < sizes[b]; ++k) {
      const double saved = blocks[b][k];
      blocks[b][k] = saved + h;
      const Eigen::VectorXd fp = rows(blocks);
      blocks[b][k] = saved - h;
      const Eigen::VectorXd fm = rows(blocks);
      blocks[b][k] = saved;
      F.col(first_column[b] + k) = (fp - fm) / (2.0 * h);
    }
  }
  EXPECT_NEAR(y.squaredNorm(), f.squaredNorm(), 1e-10 * f.squaredNorm());
  // Central differences with h = 1e-6 on rows whose third derivatives are of order 1e2 carry a
  // relative error near 1e-8; 1e-6 leaves room for the products.
  const Eigen::VectorXd g_ref = F.transpose() * f;
  EXPECT_LT((J.transpose() * y - g_ref).norm(), 1e-6 * g_ref.norm());
  const Eigen::MatrixXd H_ref = F.transpose() * F;
  EXPECT_LT((J.transpose() * J - H_ref).norm(), 1e-6 * H_ref.norm());
}

// The residual is continuous as tau carries t + tau across a knot: the segment changes, the value
// does not jump (the spline is C^2).
TEST(RadarSpanCostFunctionTest, ContinuousAcrossSegmentBoundary) {
  SpanFixture fixture(13);
  const Timestamp stamp = fixture.helper.grid().t0() + std::chrono::milliseconds(400);
  std::unique_ptr<ceres::CostFunction> cost(
      EgoVelocityResidual::Create(MakeEstimate(), stamp, fixture.helper));
  std::vector<double*> blocks = fixture.Blocks();
  std::array<double, 3> below{}, above{};
  fixture.tau = -1e-9;
  ASSERT_TRUE(cost->Evaluate(blocks.data(), below.data(), nullptr));
  fixture.tau = 1e-9;
  ASSERT_TRUE(cost->Evaluate(blocks.data(), above.data(), nullptr));
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(below[i], above[i], 1e-5);
  // Outside the span the residual refuses to evaluate.
  fixture.tau = 0.9;
  EXPECT_FALSE(cost->Evaluate(blocks.data(), below.data(), nullptr));
}

// The 4-number block has the cost, gradient and Gauss-Newton matrix of the N robustified rows.
TEST(DopplerResidualTest, CompressionKeepsCostGradientAndGaussNewtonMatrix) {
  const Eigen::Vector3d v_true(0.5, 1.0, -0.1);
  const DopplerResidual model = MakeDopplerModel(7, v_true);
  const Eigen::Vector3d v_eval = v_true + Eigen::Vector3d(0.03, -0.02, 0.05);
  const std::optional<testing::DopplerBlock> block = testing::EvaluateDopplerBlock(model, v_eval);
  ASSERT_TRUE(block.has_value());
  const Eigen::Vector4d& yv = block->y;
  const Eigen::Matrix<double, 4, 3>& J = block->J;
  // The N-row reference with its Jacobian by forward differences of the exact transform.
  const Eigen::Index n = static_cast<Eigen::Index>(model.size());
  Eigen::VectorXd f(n);
  Eigen::MatrixXd F(n, 3);
  double cost = 0.0;
  const double c = model.cauchy_sigmas;
  for (Eigen::Index i = 0; i < n; ++i) {
    const std::size_t k = static_cast<std::size_t>(i);
    const double r = (model.doppler_mps[k] + model.directions[k].dot(v_eval)) / model.sigma_mps;
    f[i] = CauchyRobustResidual(r, c);
    cost += c * c * std::log1p(r * r / (c * c));
    F.row(i) = CauchyRobustDerivative(r, c) / model.sigma_mps * model.directions[k].transpose();
  }
  EXPECT_NEAR(yv.squaredNorm(), cost, 1e-10 * cost);
  EXPECT_NEAR(f.squaredNorm(), cost, 1e-10 * cost);
  const Eigen::Vector3d g_ref = F.transpose() * f;
  const Eigen::Vector3d g = J.transpose() * yv;
  EXPECT_LT((g - g_ref).norm(), 1e-9 * g_ref.norm());
  const Eigen::Matrix3d H_ref = F.transpose() * F;
  const Eigen::Matrix3d H = J.transpose() * J;
  EXPECT_LT((H - H_ref).norm(), 1e-9 * H_ref.norm());
}

TEST(DopplerResidualTest, CauchyTransformSquaresToTheLossAndDerivativeMatches) {
  const double c = 2.0;
  for (double r : {0.0, 1e-6, 0.3, -1.0, 2.0, -7.5, 40.0}) {
    const double f = CauchyRobustResidual(r, c);
    EXPECT_NEAR(f * f, c * c * std::log1p(r * r / (c * c)), 1e-12 * (1.0 + f * f)) << r;
    EXPECT_GE(f * r, 0.0);  // odd, sign-preserving
    const double h = 1e-6;
    const double numeric =
        (CauchyRobustResidual(r + h, c) - CauchyRobustResidual(r - h, c)) / (2.0 * h);
    EXPECT_NEAR(CauchyRobustDerivative(r, c), numeric, 1e-7) << r;
  }
}

TEST(ExtrinsicPriorResidualTest, ZeroAtThePriorAndWeightedLogOtherwise) {
  geometry::SE3<double> prior;
  prior.R = geometry::ExpSO3<double>(Eigen::Vector3d(0.1, -0.4, 1.2));
  prior.t = Eigen::Vector3d(0.3, -0.1, 0.05);
  std::unique_ptr<ceres::CostFunction> cost(ExtrinsicPriorResidual::Create(prior, 0.1, 0.5));
  Eigen::Quaterniond q(prior.R);
  std::array<double, 3> t = {prior.t.x(), prior.t.y(), prior.t.z()};
  std::array<double, 6> r{};
  const double* blocks[2] = {q.coeffs().data(), t.data()};
  ASSERT_TRUE(cost->Evaluate(blocks, r.data(), nullptr));
  for (double v : r) EXPECT_NEAR(v, 0.0, 1e-12);
  // Pure translation offset: rho = R_cr^T (t_prior - t_cr), phi = 0.
  t[0] += 0.02;
  ASSERT_TRUE(cost->Evaluate(blocks, r.data(), nullptr));
  const Eigen::Vector3d rho = prior.R.transpose() * Eigen::Vector3d(-0.02, 0.0, 0.0) / 0.1;
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(r[static_cast<std::size_t>(i)], rho[i], 1e-12);
    EXPECT_NEAR(r[static_cast<std::size_t>(3 + i)], 0.0, 1e-12);
  }
}

TEST(RotationVectorQuaternionManifoldTest, PlusIsTheLeftRotationVector) {
  RotationVectorQuaternionManifold manifold;
  const Eigen::Quaterniond x(geometry::ExpSO3<double>(Eigen::Vector3d(0.4, 0.2, -0.9)));
  const Eigen::Vector3d d(0.05, -0.02, 0.03);
  Eigen::Quaterniond y;
  ASSERT_TRUE(manifold.Plus(x.coeffs().data(), d.data(), y.coeffs().data()));
  const Eigen::Matrix3d expected = geometry::ExpSO3<double>(d) * x.toRotationMatrix();
  EXPECT_LT((y.toRotationMatrix() - expected).norm(), 1e-12);
  Eigen::Vector3d back;
  ASSERT_TRUE(manifold.Minus(y.coeffs().data(), x.coeffs().data(), back.data()));
  EXPECT_LT((back - d).norm(), 1e-12);
}

}  // namespace
}  // namespace radcal::calib
