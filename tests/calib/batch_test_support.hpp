// Shared vocabulary of the batch calibration tests: simulated scenarios with a perturbed initial
// guess, and the error of a result against the truth in the parameter order of the covariance.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <string>

#include "radcal/calib/calibration_parameters.hpp"
#include "radcal/calib/calibration_result.hpp"
#include "radcal/geometry/so3.hpp"
#include "radcal/sim/random.hpp"
#include "radcal/sim/scenario.hpp"

namespace radcal::calib::testing {

/// A scenario of `duration_s` with camera pose noise of 1 mrad and 1 mm (metric) and the
/// simulator's default radar (Doppler noise 0.05 m/s, 10 % outliers, 64 points per frame).
inline sim::ScenarioOptions MakeScenarioOptions(sim::TrajectoryProfile profile, std::uint64_t seed,
                                                bool metric, double duration_s = 30.0) {
  sim::ScenarioOptions options = sim::ScenarioOptions::ForProfile(profile, seed);
  options.duration_s = duration_s;
  options.metric = metric;
  options.camera.rotation_sigma_rad = 1e-3;
  options.camera.translation_sigma_m = 1e-3;
  return options;
}

inline CalibrationParameters Truth(const sim::Scenario& scenario) {
  CalibrationParameters truth;
  truth.T_cr = scenario.truth.T_cr;
  truth.time_offset_s = ToSeconds(scenario.truth.time_offset);
  truth.scale = scenario.truth.scale;
  return truth;
}

/// The truth moved by `rotation_rad` about a random axis, `translation_m` in a random direction,
/// `time_offset_s` and a relative `scale_fraction` (signs drawn at random).
inline CalibrationParameters Perturb(const CalibrationParameters& truth, std::uint64_t seed,
                                     double rotation_rad, double translation_m,
                                     double time_offset_s, double scale_fraction) {
  sim::Random rng(seed);
  auto unit = [&rng] {
    Eigen::Vector3d v(rng.Gaussian(1.0), rng.Gaussian(1.0), rng.Gaussian(1.0));
    return Eigen::Vector3d(v.normalized());
  };
  auto sign = [&rng] { return rng.Uniform(0.0, 1.0) < 0.5 ? -1.0 : 1.0; };
  CalibrationParameters guess = truth;
  guess.T_cr.R = geometry::ExpSO3<double>(Eigen::Vector3d(rotation_rad * unit())) * truth.T_cr.R;
  guess.T_cr.t = truth.T_cr.t + translation_m * unit();
  guess.time_offset_s = truth.time_offset_s + sign() * time_offset_s;
  guess.scale = truth.scale * (1.0 + sign() * scale_fraction);
  return guess;
}

/// estimate - truth in the covariance's order: rotation vector of R_est R_true^T (camera frame,
/// the left perturbation), t, tau and (when with_scale) scale.
inline Eigen::VectorXd Error(const CalibrationResult& result, const CalibrationParameters& truth,
                             bool with_scale) {
  Eigen::VectorXd e(with_scale ? 8 : 7);
  e.head<3>() = geometry::LogSO3<double>(result.parameters.T_cr.R * truth.T_cr.R.transpose());
  e.segment<3>(3) = result.parameters.T_cr.t - truth.T_cr.t;
  e[6] = result.parameters.time_offset_s - truth.time_offset_s;
  if (with_scale) e[7] = result.parameters.scale - truth.scale;
  return e;
}

// Absolute limits at the default noise (the work order's targets).
inline constexpr double kMaxRotationErrorRad = 0.5 * std::numbers::pi / 180.0;
inline constexpr double kMaxTranslationErrorM = 0.03;
inline constexpr double kMaxTimeOffsetErrorS = 0.003;
inline constexpr double kMaxScaleErrorFraction = 0.01;

/// An ok result with a covariance whose every component lies within 4 reported sigma of the
/// truth (a 4-sigma excursion of a correct Gaussian has a chance of 6e-5) and below the
/// absolute limits, which scale with the noise: `noise_factor` is the scenario's radar noise in
/// units of the default's.
inline void ExpectAccurate(const CalibrationResult& r, const CalibrationParameters& truth,
                           const std::string& label, double noise_factor = 1.0) {
  ASSERT_EQ(r.status, CalibrationStatus::kOk) << label << ": " << r.message;
  ASSERT_TRUE(r.has_covariance) << label;
  const bool with_scale = r.parameter_names.size() == 8;
  const Eigen::VectorXd e = Error(r, truth, with_scale);
  for (Eigen::Index i = 0; i < e.size(); ++i) {
    EXPECT_LE(std::abs(e[i]), 4.0 * r.stddev[i])
        << label << ": " << r.parameter_names[static_cast<std::size_t>(i)] << " error " << e[i]
        << " stddev " << r.stddev[i];
  }
  EXPECT_LE(e.head<3>().norm(), noise_factor * kMaxRotationErrorRad) << label;
  EXPECT_LE(e.segment<3>(3).norm(), noise_factor * kMaxTranslationErrorM) << label;
  EXPECT_LE(std::abs(e[6]), noise_factor * kMaxTimeOffsetErrorS) << label;
  if (with_scale) {
    EXPECT_LE(std::abs(e[7]) / truth.scale, noise_factor * kMaxScaleErrorFraction) << label;
  }
}

}  // namespace radcal::calib::testing
