#include "radcal/radar/ego_velocity_estimator.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <numbers>
#include <vector>

#include "radcal/sim/random.hpp"
#include "radcal/sim/scenario.hpp"

namespace radcal::radar {
namespace {

using sim::TrajectoryProfile;

/// Accumulates the error of the estimates of ok frames against the truth.
struct Consistency {
  std::size_t ok = 0;
  std::size_t zero = 0;
  std::size_t frames = 0;
  double nees_sum = 0.0;
  // With sigma^2 estimated from m = N - d residual degrees of freedom, e^T Sigma^-1 e follows
  // d F(d, m), whose mean is d m / (m - 2), a little above d; this sums it per frame.
  double expected_nees_sum = 0.0;
  Eigen::Vector3d error_sum = Eigen::Vector3d::Zero();
  Eigen::Vector3d variance_sum = Eigen::Vector3d::Zero();

  void Add(const EgoVelocityResult& result, const Eigen::Vector3d& v_true, int d) {
    ++frames;
    if (result.status == EgoVelocityStatus::kZero) ++zero;
    if (result.status != EgoVelocityStatus::kOk) return;
    ++ok;
    const Eigen::Vector3d e = result.v_r_mps - v_true;
    const auto e_d = e.head(d);
    const Eigen::MatrixXd P = result.covariance_v_r.topLeftCorner(d, d);
    nees_sum += e_d.dot(P.ldlt().solve(e_d));
    const double m = static_cast<double>(result.inlier_count) - d;
    expected_nees_sum += d * m / (m - 2.0);
    error_sum += e;
    variance_sum += result.covariance_v_r.diagonal();
  }
  double MeanNees() const { return nees_sum / static_cast<double>(ok); }
  double ExpectedNees() const { return expected_nees_sum / static_cast<double>(ok); }
  /// Mean error per axis in standard errors of the mean (sqrt(mean variance / ok)).
  Eigen::Vector3d MeanErrorInStandardErrors() const {
    const double n = static_cast<double>(ok);
    const Eigen::Vector3d se = (variance_sum / n / n).cwiseSqrt();
    return (error_sum / n).cwiseQuotient(se);
  }
};

/// Options matched to the simulator's noise (radar_simulator.hpp defaults), with the SNR gate
/// the thesis uses against multipath (5.2: weak ghosts are removed by radar cross-section
/// thresholding; the simulator draws ghosts at 8-16 dB).
EgoVelocityOptions SimulatorOptions() {
  EgoVelocityOptions options;
  options.doppler_sigma_mps = 0.05;
  options.azimuth_sigma_rad = 0.01;
  options.elevation_sigma_rad = 0.02;
  options.min_snr_db = 16.0;
  return options;
}

struct ScenarioCase {
  TrajectoryProfile profile;
  double outlier_fraction;
};

class EgoVelocityScenarioTest : public ::testing::TestWithParam<ScenarioCase> {};

// The estimate is consistent with its covariance and unbiased despite 10-20 % outliers.
// Band for the mean NEES, relative to the F-distribution mean d m / (m - 2) (about 3.15 here):
// the sampling standard deviation of a mean over ~1000 frames is sqrt(7.7 / 1000) ~ 0.09 (3 %),
// the 3-sigma inlier gate truncates the residuals (+4 % measured against a 5-sigma gate), and
// ghosts whose Doppler error lies inside the gate cannot be told from static points (thesis 5.2)
// and add error that the residuals only partly reveal (up to +10 % measured). Hence
// [0.90, 1.25] x the expected mean: a covariance missing its inverse (eq. 5.7 as printed), or
// off by a factor of 1.5 either way, falls outside. The mean error per axis must stay within 4
// standard errors of the mean: an outlier-driven bias of 1 % of the speed would exceed it.
TEST_P(EgoVelocityScenarioTest, ErrorIsConsistentWithCovarianceAndUnbiased) {
  const ScenarioCase c = GetParam();
  sim::ScenarioOptions scenario_options = sim::ScenarioOptions::ForProfile(c.profile, 7);
  scenario_options.radar.outlier_fraction = c.outlier_fraction;
  const sim::Scenario scenario = sim::GenerateScenario(scenario_options);
  EgoVelocityEstimator estimator(SimulatorOptions());
  EgoVelocityResult result;
  Consistency consistency;
  std::size_t outliers_in_fit = 0;
  for (std::size_t k = 0; k < scenario.radar_frames.size(); ++k) {
    estimator.Estimate(scenario.radar_frames[k], &result);
    consistency.Add(result, scenario.radar_truth[k].v_r_mps, 3);
    if (result.status != EgoVelocityStatus::kOk) continue;
    for (std::size_t i = 0; i < result.inlier_mask.size(); ++i) {
      if (result.inlier_mask[i] && scenario.radar_truth[k].labels[i] != sim::PointLabel::kStatic) {
        ++outliers_in_fit;
      }
    }
  }
  // Most frames are usable: vehicle frames over a flat lot sometimes lack elevation spread.
  EXPECT_GE(consistency.ok + consistency.zero, 0.8 * static_cast<double>(consistency.frames));
  const double ratio = consistency.MeanNees() / consistency.ExpectedNees();
  EXPECT_GT(ratio, 0.90) << "mean NEES " << consistency.MeanNees();
  EXPECT_LT(ratio, 1.25) << "mean NEES " << consistency.MeanNees();
  const Eigen::Vector3d bias = consistency.MeanErrorInStandardErrors();
  for (int axis = 0; axis < 3; ++axis) EXPECT_LT(std::abs(bias[axis]), 4.0) << "axis " << axis;
  // RANSAC and the SNR gate keep nearly every outlier out of the fit: under one per 20 frames.
  EXPECT_LT(static_cast<double>(outliers_in_fit), 0.05 * static_cast<double>(consistency.ok));
}

INSTANTIATE_TEST_SUITE_P(Profiles, EgoVelocityScenarioTest,
                         ::testing::Values(ScenarioCase{TrajectoryProfile::kHandheld, 0.1},
                                           ScenarioCase{TrajectoryProfile::kHandheld, 0.2},
                                           ScenarioCase{TrajectoryProfile::kAgile, 0.1},
                                           ScenarioCase{TrajectoryProfile::kAgile, 0.2},
                                           ScenarioCase{TrajectoryProfile::kVehicle, 0.1},
                                           ScenarioCase{TrajectoryProfile::kVehicle, 0.2}),
                         [](const ::testing::TestParamInfo<ScenarioCase>& param_info) {
                           return std::string(sim::ToString(param_info.param.profile)) + "_" +
                                  std::to_string(static_cast<int>(
                                      std::lround(param_info.param.outlier_fraction * 100))) +
                                  "pct";
                         });

/// A frame of `n` static points at random directions within +-60 deg azimuth and
/// +-`max_elevation` elevation, seen by a radar moving at v_r, with Doppler noise sigma.
RadarFrame StaticFrame(sim::Random& rng, std::size_t n, const Eigen::Vector3d& v_r,
                       double doppler_sigma, double max_elevation = 0.35) {
  RadarFrame frame;
  for (std::size_t i = 0; i < n; ++i) {
    const double azimuth = rng.Uniform(-1.05, 1.05);
    const double elevation = max_elevation > 0.0 ? rng.Uniform(-max_elevation, max_elevation) : 0.0;
    const double range = rng.Uniform(1.0, 30.0);
    const Eigen::Vector3d u(std::sin(azimuth) * std::cos(elevation),
                            std::cos(azimuth) * std::cos(elevation), std::sin(elevation));
    RadarPoint p;
    p.x_m = static_cast<float>(range * u.x());
    p.y_m = static_cast<float>(range * u.y());
    p.z_m = static_cast<float>(range * u.z());
    p.doppler_mps = static_cast<float>(-u.dot(v_r) + rng.Gaussian(doppler_sigma));
    p.snr_db = 20.0F;
    frame.points.push_back(p);
  }
  return frame;
}

/// Appends `n` points whose Dopplers belong to no common velocity.
void AddOutliers(sim::Random& rng, std::size_t n, RadarFrame* frame) {
  for (std::size_t i = 0; i < n; ++i) {
    RadarPoint p;
    p.x_m = static_cast<float>(rng.Uniform(-10.0, 10.0));
    p.y_m = static_cast<float>(rng.Uniform(2.0, 20.0));
    p.z_m = static_cast<float>(rng.Uniform(-2.0, 2.0));
    p.doppler_mps = static_cast<float>(rng.Uniform(-5.0, 5.0));
    p.snr_db = 20.0F;
    frame->points.push_back(p);
  }
}

TEST(EgoVelocityEstimatorTest, StandstillGivesZeroWithSmallCovariance) {
  sim::Random rng(3);
  EgoVelocityEstimator estimator(EgoVelocityOptions{});
  RadarFrame frame = StaticFrame(rng, 40, Eigen::Vector3d::Zero(), 0.01);
  AddOutliers(rng, 6, &frame);
  const EgoVelocityResult result = estimator.Estimate(frame);
  ASSERT_EQ(result.status, EgoVelocityStatus::kZero);
  EXPECT_EQ(result.v_r_mps, Eigen::Vector3d::Zero());
  EXPECT_GE(result.inlier_count, 38U);
  // sigma 0.01 m/s over 40 directions: a few cm/s at most on the weak vertical axis.
  EXPECT_LT(result.covariance_v_r.diagonal().maxCoeff(), 0.05 * 0.05);
  EXPECT_GT(result.covariance_v_r.ldlt().vectorD().minCoeff(), 0.0);

  // A sensor at rest that reports the zero Doppler bin exactly: the least sigma keeps the
  // covariance positive definite.
  for (RadarPoint& p : frame.points) p.doppler_mps = 0.0F;
  const EgoVelocityResult exact = estimator.Estimate(frame);
  ASSERT_EQ(exact.status, EgoVelocityStatus::kZero);
  EXPECT_DOUBLE_EQ(exact.residual_sigma_mps, EgoVelocityOptions{}.zero_velocity_min_sigma_mps);
  EXPECT_GT(exact.covariance_v_r.ldlt().vectorD().minCoeff(), 0.0);
}

TEST(EgoVelocityEstimatorTest, SlowMotionIsNotMistakenForStandstill) {
  sim::Random rng(4);
  EgoVelocityEstimator estimator(EgoVelocityOptions{});
  const Eigen::Vector3d v_r(0.1, 0.3, 0.0);
  const EgoVelocityResult result = estimator.Estimate(StaticFrame(rng, 40, v_r, 0.01));
  ASSERT_EQ(result.status, EgoVelocityStatus::kOk);
  EXPECT_LT((result.v_r_mps - v_r).norm(), 0.05);
}

TEST(EgoVelocityEstimatorTest, TooFewPointsAndGates) {
  sim::Random rng(5);
  EgoVelocityEstimator estimator(EgoVelocityOptions{});
  const Eigen::Vector3d v_r(0.5, 1.5, 0.1);
  EXPECT_EQ(estimator.Estimate(StaticFrame(rng, 14, v_r, 0.05)).status,
            EgoVelocityStatus::kTooFewPoints);
  EXPECT_EQ(estimator.Estimate(RadarFrame{}).status, EgoVelocityStatus::kTooFewPoints);

  // 30 points of which 20 lie beyond the range gate.
  EgoVelocityOptions gated;
  gated.max_range_m = 0.5;
  RadarFrame frame = StaticFrame(rng, 30, v_r, 0.05);
  for (std::size_t i = 0; i < 10; ++i) {
    frame.points[i].x_m = 0.0F;
    frame.points[i].y_m = 0.4F;
    frame.points[i].z_m = 0.0F;
  }
  const EgoVelocityResult by_range = EgoVelocityEstimator(gated).Estimate(frame);
  EXPECT_EQ(by_range.status, EgoVelocityStatus::kTooFewPoints);
  EXPECT_EQ(by_range.gated_count, 10U);

  // The SNR gate applies to frames with SNR and is skipped for frames without.
  EgoVelocityOptions snr_gate;
  snr_gate.min_snr_db = 25.0;
  RadarFrame weak = StaticFrame(rng, 30, v_r, 0.05);  // every SNR is 20 dB
  EXPECT_EQ(EgoVelocityEstimator(snr_gate).Estimate(weak).status, EgoVelocityStatus::kTooFewPoints);
  for (RadarPoint& p : weak.points) p.snr_db = 0.0F;
  EXPECT_EQ(EgoVelocityEstimator(snr_gate).Estimate(weak).status, EgoVelocityStatus::kOk);

  // Field of view: keep azimuth in [0, 1.1] only, about half the points.
  EgoVelocityOptions fov;
  fov.min_azimuth_rad = 0.0;
  const RadarFrame wide = StaticFrame(rng, 60, v_r, 0.05);
  const EgoVelocityResult half = EgoVelocityEstimator(fov).Estimate(wide);
  std::size_t right = 0;
  for (const RadarPoint& p : wide.points) right += p.x_m >= 0.0F ? 1U : 0U;
  EXPECT_EQ(half.gated_count, right);

  // Non-finite points are dropped, not propagated.
  RadarFrame broken = StaticFrame(rng, 30, v_r, 0.05);
  broken.points[3].doppler_mps = std::numeric_limits<float>::quiet_NaN();
  broken.points[4].x_m = std::numeric_limits<float>::infinity();
  const EgoVelocityResult cleaned = estimator.Estimate(broken);
  EXPECT_EQ(cleaned.gated_count, 28U);
  EXPECT_EQ(cleaned.status, EgoVelocityStatus::kOk);
  EXPECT_TRUE(cleaned.v_r_mps.allFinite());
}

TEST(EgoVelocityEstimatorTest, FewInliersAndLowInlierRatio) {
  sim::Random rng(6);
  EgoVelocityEstimator estimator(EgoVelocityOptions{});
  const Eigen::Vector3d v_r(0.8, 2.0, -0.2);
  // 12 static points (below the 15 inliers required) among 20 outliers.
  RadarFrame few = StaticFrame(rng, 12, v_r, 0.05);
  AddOutliers(rng, 20, &few);
  EXPECT_EQ(estimator.Estimate(few).status, EgoVelocityStatus::kTooFewInliers);
  // 30 static points among 40 outliers: enough inliers, but 30 / 70 < 0.5.
  RadarFrame crowded = StaticFrame(rng, 30, v_r, 0.05);
  AddOutliers(rng, 40, &crowded);
  const EgoVelocityResult result = estimator.Estimate(crowded);
  EXPECT_EQ(result.status, EgoVelocityStatus::kLowInlierRatio);
  EXPECT_GE(result.inlier_count, 29U);
  // The same frame passes with a lower required ratio, and finds the velocity.
  EgoVelocityOptions lenient;
  lenient.min_inlier_ratio = 0.4;
  const EgoVelocityResult accepted = EgoVelocityEstimator(lenient).Estimate(crowded);
  ASSERT_EQ(accepted.status, EgoVelocityStatus::kOk);
  EXPECT_LT((accepted.v_r_mps - v_r).norm(), 0.1);
}

TEST(EgoVelocityEstimatorTest, PointsAlongOneDirectionAreIllConditioned) {
  sim::Random rng(7);
  EgoVelocityEstimator estimator(EgoVelocityOptions{});
  const Eigen::Vector3d v_r(0.5, 1.5, 0.1);
  RadarFrame frame;
  for (int i = 0; i < 40; ++i) {
    // Within 0.3 deg of one line of sight: only the velocity along it is observed.
    const Eigen::Vector3d u = (Eigen::Vector3d(0.3, 1.0, 0.1) + rng.Gaussian3(0.005)).normalized();
    RadarPoint p;
    const double range = rng.Uniform(2.0, 30.0);
    p.x_m = static_cast<float>(range * u.x());
    p.y_m = static_cast<float>(range * u.y());
    p.z_m = static_cast<float>(range * u.z());
    p.doppler_mps = static_cast<float>(-u.dot(v_r) + rng.Gaussian(0.05));
    frame.points.push_back(p);
  }
  const EgoVelocityResult result = estimator.Estimate(frame);
  EXPECT_EQ(result.status, EgoVelocityStatus::kIllConditioned);
  EXPECT_EQ(result.covariance_v_r, Eigen::Matrix3d::Zero());
}

TEST(EgoVelocityEstimatorTest, AdaptiveIterationCount) {
  sim::Random rng(8);
  EgoVelocityOptions options;
  EgoVelocityEstimator estimator(options);
  const Eigen::Vector3d v_r(0.5, 1.5, 0.1);
  // All inliers: the first good sample already demands fewer than the least count.
  const EgoVelocityResult clean = estimator.Estimate(StaticFrame(rng, 50, v_r, 0.05));
  EXPECT_EQ(clean.iterations, options.ransac_min_iterations);
  // 60 % inliers need log(0.01) / log(1 - 0.6^3) = 19 samples, more than the least count.
  RadarFrame noisy = StaticFrame(rng, 60, v_r, 0.05);
  AddOutliers(rng, 40, &noisy);
  EgoVelocityOptions lenient = options;
  lenient.min_inlier_ratio = 0.3;
  const EgoVelocityResult result = EgoVelocityEstimator(lenient).Estimate(noisy);
  EXPECT_EQ(result.status, EgoVelocityStatus::kOk);
  EXPECT_GE(result.iterations, 19);
  EXPECT_LE(result.iterations, options.ransac_max_iterations);
}

TEST(EgoVelocityEstimatorTest, DeterministicForASeed) {
  sim::ScenarioOptions scenario_options =
      sim::ScenarioOptions::ForProfile(TrajectoryProfile::kHandheld, 11);
  scenario_options.duration_s = 10.0;
  scenario_options.radar.outlier_fraction = 0.3;
  const sim::Scenario scenario = sim::GenerateScenario(scenario_options);
  EgoVelocityOptions options = SimulatorOptions();
  EgoVelocityEstimator a(options);
  EgoVelocityEstimator b(options);
  options.ransac_seed = 12345;
  EgoVelocityEstimator other_seed(options);
  std::size_t iteration_differences = 0;
  for (const RadarFrame& frame : scenario.radar_frames) {
    const EgoVelocityResult ra = a.Estimate(frame);
    // Running the frame twice, or in another instance, gives bit-identical results.
    const EgoVelocityResult again = a.Estimate(frame);
    const EgoVelocityResult rb = b.Estimate(frame);
    for (const EgoVelocityResult* r : {&again, &rb}) {
      EXPECT_EQ(r->status, ra.status);
      EXPECT_EQ(r->v_r_mps, ra.v_r_mps);
      EXPECT_EQ(r->covariance_v_r, ra.covariance_v_r);
      EXPECT_EQ(r->inlier_mask, ra.inlier_mask);
      EXPECT_EQ(r->iterations, ra.iterations);
    }
    iteration_differences += other_seed.Estimate(frame).iterations != ra.iterations ? 1U : 0U;
  }
  // The seed does drive the samples: another seed draws other samples somewhere.
  EXPECT_GT(iteration_differences, 0U);
}

// The simulator aliases every Doppler into [-v_max, v_max) with v_max = 2.56 m/s (a TI profile
// docs/conventions.md mentions) while the car drives at 2.2-7.8 m/s: most Dopplers are folded.
TEST(EgoVelocityEstimatorTest, UnwrapsAliasedDopplers) {
  sim::ScenarioOptions scenario_options =
      sim::ScenarioOptions::ForProfile(TrajectoryProfile::kVehicle, 7);
  scenario_options.duration_s = 30.0;
  scenario_options.radar.doppler_ambiguity_mps = 2.56;
  const sim::Scenario scenario = sim::GenerateScenario(scenario_options);

  EgoVelocityOptions options = SimulatorOptions();
  options.doppler_ambiguity_mps = 2.56;
  options.max_unwrap_folds = 2;
  EgoVelocityEstimator unwrapping(options);
  EgoVelocityEstimator naive(SimulatorOptions());
  std::size_t frames = 0;
  std::size_t ok = 0;
  std::size_t wrong = 0;
  std::size_t unwrapped_frames = 0;
  std::size_t with_prior = 0;
  std::size_t naive_close = 0;
  for (std::size_t k = 0; k < scenario.radar_frames.size(); ++k) {
    const Eigen::Vector3d& v_true = scenario.radar_truth[k].v_r_mps;
    const EgoVelocityResult result = unwrapping.Estimate(scenario.radar_frames[k]);
    ++frames;
    if (k == 0) {
      EXPECT_FALSE(result.used_prior);
    }
    if (result.status == EgoVelocityStatus::kOk) {
      ++ok;
      with_prior += result.used_prior ? 1U : 0U;
      unwrapped_frames += result.unwrapped_count > 0 ? 1U : 0U;
      const Eigen::Vector3d e = result.v_r_mps - v_true;
      // A wrong fold pattern moves the estimate by a sizeable part of 2 v_max = 5.12 m/s.
      wrong += e.norm() > 1.0 ? 1U : 0U;
    }
    const EgoVelocityResult plain = naive.Estimate(scenario.radar_frames[k]);
    if (plain.status == EgoVelocityStatus::kOk) {
      naive_close += (plain.v_r_mps - v_true).norm() < 0.5 ? 1U : 0U;
    }
  }
  EXPECT_GE(ok, frames / 2);
  EXPECT_GT(unwrapped_frames, ok / 2);
  EXPECT_GT(with_prior, ok / 2);
  // A +-60 deg field of view at 2.5 x v_max leaves a few fold patterns that explain most of a
  // sparse frame, and without a recent prior (the frames before failed) the wrong one can win:
  // a known limitation, measured at 6 of 501 ok frames (4 of them a vz off by 1-2 m/s where the
  // flat lot gives little elevation spread). The bound guards against regressions: 2 %.
  EXPECT_LE(wrong, ok / 50) << ok << " ok frames";
  // Without unwrapping the same frames rarely give the right velocity.
  EXPECT_LT(naive_close, frames / 4);
}

TEST(EgoVelocityEstimatorTest, UnwrapsWithoutPrior) {
  sim::Random rng(9);
  EgoVelocityOptions options;
  options.doppler_ambiguity_mps = 2.0;
  EgoVelocityEstimator estimator(options);
  const Eigen::Vector3d v_r(1.0, 4.5, 0.2);  // every forward Doppler beyond v_max
  RadarFrame frame = StaticFrame(rng, 50, v_r, 0.05);
  AddOutliers(rng, 8, &frame);
  for (RadarPoint& p : frame.points) {
    p.doppler_mps = static_cast<float>(sim::WrapDoppler(static_cast<double>(p.doppler_mps), 2.0));
  }
  const EgoVelocityResult result = estimator.Estimate(frame);
  ASSERT_EQ(result.status, EgoVelocityStatus::kOk);
  EXPECT_FALSE(result.used_prior);
  EXPECT_GT(result.unwrapped_count, 40U);
  const Eigen::Vector3d e = result.v_r_mps - v_r;
  EXPECT_LT(e.dot(result.covariance_v_r.ldlt().solve(e)), 16.27);  // chi^2_3, p = 0.999
}

TEST(EgoVelocityEstimatorTest, PlanarModeOnFlatData) {
  sim::Random rng(10);
  const Eigen::Vector3d v_r(0.7, 3.0, 0.0);
  EgoVelocityEstimator estimator(EgoVelocityOptions{});
  Consistency consistency;
  for (int k = 0; k < 500; ++k) {
    RadarFrame frame = StaticFrame(rng, 40, v_r, 0.05, 0.0);
    AddOutliers(rng, 6, &frame);
    for (RadarPoint& p : frame.points) p.z_m = 0.0F;
    const EgoVelocityResult result = estimator.Estimate(frame);
    ASSERT_EQ(result.status, EgoVelocityStatus::kOk);
    ASSERT_TRUE(result.planar);
    EXPECT_EQ(result.v_r_mps.z(), 0.0);
    EXPECT_EQ(result.covariance_v_r.row(2), Eigen::RowVector3d::Zero());
    EXPECT_EQ(result.covariance_v_r.col(2), Eigen::Vector3d::Zero());
    consistency.Add(result, v_r, 2);
  }
  // No angle noise and no ghosts here: only the sampling band (sqrt(2 x 2 / 500) ~ 0.09 on a mean
  // near 2.1) and the gate's truncation.
  const double ratio = consistency.MeanNees() / consistency.ExpectedNees();
  EXPECT_GT(ratio, 0.85);
  EXPECT_LT(ratio, 1.15);
  EXPECT_LT(consistency.MeanErrorInStandardErrors().head<2>().cwiseAbs().maxCoeff(), 4.0);

  // Forced 3-D on the same data: vz is unobservable.
  EgoVelocityOptions spatial;
  spatial.model = EgoVelocityModel::kSpatial;
  RadarFrame flat = StaticFrame(rng, 40, v_r, 0.05, 0.0);
  for (RadarPoint& p : flat.points) p.z_m = 0.0F;
  EXPECT_EQ(EgoVelocityEstimator(spatial).Estimate(flat).status,
            EgoVelocityStatus::kIllConditioned);
}

TEST(EgoVelocityEstimatorTest, OrthogonalDistanceAgreesWithLeastSquaresAtLowAngleNoise) {
  sim::Random rng(12);
  EgoVelocityOptions odr_options;
  odr_options.fit = EgoVelocityFit::kOrthogonalDistance;
  EgoVelocityEstimator least_squares(EgoVelocityOptions{});
  EgoVelocityEstimator odr(odr_options);
  for (int k = 0; k < 50; ++k) {
    RadarFrame frame = StaticFrame(rng, 40, Eigen::Vector3d(0.4, 1.2, 0.1), 0.05);
    AddOutliers(rng, 6, &frame);
    const EgoVelocityResult a = least_squares.Estimate(frame);
    const EgoVelocityResult b = odr.Estimate(frame);
    ASSERT_EQ(a.status, EgoVelocityStatus::kOk);
    ASSERT_EQ(b.status, EgoVelocityStatus::kOk);
    // At 1.3 m/s, 0.02 rad of angle noise adds at most 0.026 m/s to a 0.05 m/s Doppler sigma:
    // the weights vary by under 30 %, so the fits differ by a fraction of a standard deviation.
    const Eigen::Vector3d d = b.v_r_mps - a.v_r_mps;
    EXPECT_LT(d.dot(a.covariance_v_r.ldlt().solve(d)), 0.25);
    EXPECT_NEAR(b.covariance_v_r.trace() / a.covariance_v_r.trace(), 1.0, 0.3);
  }
}

}  // namespace
}  // namespace radcal::radar
