// Calibration accuracy on the thesis protocol (section 5.6.1), with Cramer-Rao bounds and NEES.
//
//   radcal_calibration_accuracy_bench [--trials N] [--duration S] [--knot-spacing S]
//                                     [--profiles handheld,agile] [--residuals
//                                     doppler,ego_velocity]
//                                     [--threads N] [--vehicle-trials N]
//                                     [--outliers FRACTION] [--multipath-share SHARE]
//
// Cells: trajectory (handheld = high linear / low rotational velocity, agile = the reverse) x
// radar ego-velocity noise sigma_r (0.05, 0.2 m/s) x checkerboard corner noise sigma_c (0.1, 0.4
// px), unknown scale, N trials per cell, each a fresh seed (trajectory, mounting, tau, scale,
// noise). The radar is simulated per detection, so sigma_r is reached through the Doppler noise of
// one detection: for each trajectory the bench first measures the ego-velocity error per axis that
// a Doppler sigma gives and picks the Doppler sigma that yields sigma_r (the tightly coupled
// residual then sees exactly that per-detection noise). Every trial runs the full pipeline with
// no initial guess (closed form, batch, static-scene refit), and separately evaluates the
// information at the true parameters (zero solver iterations from the truth) for the Cramer-Rao
// bound.
//
// Reported per cell and residual: median and 95th percentile of the rotation (deg), translation
// (cm), time offset (ms) and scale (%) errors; per parameter the RMSE and the root mean CRB and
// their ratio; the mean NEES (dimension 8) of the reported covariance; trials that did not end ok;
// the median wall time of the whole pipeline.
// Under each cell, the same medians and 95th percentiles for errors drawn from each trial's
// Cramer-Rao covariance: what an efficient unbiased estimator would reach, so a target below that
// row is out of reach of any estimator on that trajectory and window.
// Then the vehicle profile without and with an extrinsic prior (0.1 m, 30 deg): NEES and the
// median |error| / stddev per parameter, against the reported covariance and against the bound at
// the truth (with the prior, nothing held). --trials 0 runs the vehicle part alone.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <numbers>
#include <string>
#include <thread>
#include <vector>

#include "radcal/calib/batch_calibrator.hpp"
#include "radcal/calib/calibration_pipeline.hpp"
#include "radcal/geometry/so3.hpp"
#include "radcal/radar/ego_velocity_estimator.hpp"
#include "radcal/sim/radar_simulator.hpp"
#include "radcal/sim/random.hpp"
#include "radcal/sim/scenario.hpp"

namespace {

using radcal::calib::CalibrationParameters;
using radcal::calib::CalibrationResult;
using radcal::calib::CalibrationStatus;
using radcal::calib::RadarResidualKind;
using radcal::sim::TrajectoryProfile;

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr int kDim = 8;
constexpr const char* kNames[kDim] = {"rx", "ry", "rz", "tx", "ty", "tz", "tau", "s"};

struct Settings {
  int trials = 100;
  // The window of the speed target (and of the daemon's batch): 60 s.
  double duration_s = 60.0;
  double knot_spacing_s = 0.1;
  std::vector<TrajectoryProfile> profiles = {TrajectoryProfile::kHandheld,
                                             TrajectoryProfile::kAgile};
  std::vector<RadarResidualKind> residuals = {RadarResidualKind::kDoppler,
                                              RadarResidualKind::kEgoVelocity};
  std::vector<double> radar_sigmas = {0.05, 0.2};
  std::vector<double> corner_sigmas = {0.1, 0.4};
  int threads = 1;
  int vehicle_trials = 20;
  // The thesis simulates Gaussian ego-velocity noise only; --outliers adds moving objects and
  // multipath ghosts to every frame (the simulator's default is 0.1).
  double outlier_fraction = 0.0;
  // The share of those outliers that are multipath ghosts, the rest moving objects
  // (--multipath-share; the simulator's default), to tell their effects apart.
  double multipath_share = radcal::sim::RadarSimulatorOptions{}.multipath_share;
};

radcal::sim::ScenarioOptions ScenarioFor(TrajectoryProfile profile, std::uint64_t seed,
                                         const Settings& settings, double doppler_sigma,
                                         double corner_sigma) {
  radcal::sim::ScenarioOptions options = radcal::sim::ScenarioOptions::ForProfile(profile, seed);
  options.duration_s = settings.duration_s;
  options.metric = false;
  options.radar.doppler_sigma_mps = doppler_sigma;
  options.radar.outlier_fraction = settings.outlier_fraction;
  options.radar.multipath_share = settings.multipath_share;
  if (profile != TrajectoryProfile::kVehicle) {
    options.camera.source = radcal::sim::CameraPoseSource::kCheckerboardPnp;
    options.camera.board.corner_sigma_px = corner_sigma;
  } else {
    options.metric = true;
    options.camera.rotation_sigma_rad = 1e-3;
    options.camera.translation_sigma_m = 1e-3;
  }
  return options;
}

// RMS per axis of (estimated - true) radar ego-velocity over frames with an estimate.
double EgoVelocityErrorPerAxis(const radcal::sim::Scenario& scenario) {
  radcal::radar::EgoVelocityEstimator estimator{radcal::radar::EgoVelocityOptions{}};
  radcal::radar::EgoVelocityResult ego;
  double sq = 0.0;
  std::size_t n = 0;
  for (std::size_t k = 0; k < scenario.radar_frames.size(); ++k) {
    estimator.Estimate(scenario.radar_frames[k], &ego);
    if (ego.status != radcal::radar::EgoVelocityStatus::kOk) continue;
    sq += (ego.v_r_mps - scenario.radar_truth[k].v_r_mps).squaredNorm();
    n += 3;
  }
  return n > 0 ? std::sqrt(sq / static_cast<double>(n)) : 0.0;
}

// The Doppler sigma whose ego-velocity error per axis is `target`: the error is nearly linear in
// the Doppler sigma plus a floor from the angle noise, so a few secant steps on 4 seeds suffice.
double DopplerSigmaFor(TrajectoryProfile profile, double target, const Settings& settings) {
  auto error_at = [&](double doppler_sigma) {
    double sum = 0.0;
    for (std::uint64_t seed = 900; seed < 904; ++seed) {
      sum += EgoVelocityErrorPerAxis(
          radcal::sim::GenerateScenario(ScenarioFor(profile, seed, settings, doppler_sigma, 0.1)));
    }
    return sum / 4.0;
  };
  double a = 0.5 * target, b = 2.0 * target;
  double fa = error_at(a) - target, fb = error_at(b) - target;
  for (int i = 0; i < 6 && std::abs(fb) > 0.02 * target; ++i) {
    const double c = std::max(1e-3, b - fb * (b - a) / (fb - fa));
    a = b;
    fa = fb;
    b = c;
    fb = error_at(b) - target;
  }
  return b;
}

CalibrationParameters TruthOf(const radcal::sim::Scenario& scenario) {
  CalibrationParameters truth;
  truth.T_cr = scenario.truth.T_cr;
  truth.time_offset_s = radcal::ToSeconds(scenario.truth.time_offset);
  truth.scale = scenario.truth.scale;
  return truth;
}

Eigen::VectorXd ErrorOf(const CalibrationParameters& estimate, const CalibrationParameters& truth) {
  Eigen::VectorXd e(kDim);
  e.head<3>() = radcal::geometry::LogSO3<double>(estimate.T_cr.R * truth.T_cr.R.transpose());
  e.segment<3>(3) = estimate.T_cr.t - truth.T_cr.t;
  e[6] = estimate.time_offset_s - truth.time_offset_s;
  e[7] = estimate.scale - truth.scale;
  return e;
}

// The camera poses as the simulator reported them, with each pose replaced by the true one at its
// instant (same world frame, camera units, segment and covariance).
std::vector<radcal::StampedPose> NoiseFreePoses(const radcal::sim::Scenario& scenario) {
  std::vector<radcal::StampedPose> poses = scenario.camera_poses;
  for (radcal::StampedPose& pose : poses) {
    const radcal::geometry::SE3<double> T_wc =
        scenario.truth.T_ws * scenario.rig.CameraState(pose.stamp).T_sx;
    pose.q_world_body = Eigen::Quaterniond(T_wc.R).normalized();
    pose.p_world_body = T_wc.t / scenario.truth.scale;
  }
  return poses;
}

// The Fisher information at the truth: the true parameters and the true trajectory (poses
// without their noise, weighted by the covariances the noisy ones reported). A spline through
// the noisy poses would not do: its noise-driven accelerations inflate the information of tau.
// The noise is the one the calibration measured (report).
CalibrationResult BoundAtTruth(const radcal::sim::Scenario& scenario,
                               const radcal::calib::BatchCalibrationOptions& options,
                               const radcal::calib::CalibrationReport& report) {
  radcal::calib::BatchCalibrationOptions at_truth = options;
  at_truth.max_iterations = 0;
  at_truth.ego_velocity.doppler_sigma_mps = report.doppler_sigma_mps;
  at_truth.ego_velocity.azimuth_sigma_rad = report.azimuth_sigma_rad;
  at_truth.ego_velocity.elevation_sigma_rad = report.elevation_sigma_rad;
  return radcal::calib::CalibrateBatch(scenario.radar_frames, NoiseFreePoses(scenario),
                                       TruthOf(scenario), at_truth);
}

struct Trial {
  bool ok = false;
  Eigen::VectorXd error = Eigen::VectorXd::Zero(kDim);      // scale error relative (fraction)
  Eigen::MatrixXd crb = Eigen::MatrixXd::Zero(kDim, kDim);  // scale row/column relative
  double nees = 0.0;
  double pipeline_time_s = 0.0;  // every stage, wall
};

Trial RunTrial(const radcal::sim::Scenario& scenario, RadarResidualKind residual,
               const Settings& settings) {
  radcal::calib::CalibrationOptions options;
  options.batch.radar_residual = residual;
  options.batch.knot_spacing = radcal::DurationFromSeconds(settings.knot_spacing_s);
  const CalibrationParameters truth = TruthOf(scenario);
  const radcal::calib::CalibrationReport report =
      radcal::calib::Calibrate(scenario.radar_frames, scenario.camera_poses, options);
  Trial trial;
  const CalibrationResult& r = report.result;
  trial.pipeline_time_s = report.total_time_s;
  if (r.status != CalibrationStatus::kOk || !r.has_covariance) return trial;
  trial.ok = true;
  const Eigen::VectorXd e = ErrorOf(r.parameters, truth);
  trial.nees = e.dot(r.covariance.ldlt().solve(e));
  trial.error = e;
  trial.error[7] = e[7] / truth.scale;

  const CalibrationResult bound = BoundAtTruth(scenario, options.batch, report);
  if (bound.has_covariance) {
    trial.crb = bound.covariance;
    trial.crb.row(7) /= truth.scale;
    trial.crb.col(7) /= truth.scale;
  }
  return trial;
}

// The four error magnitudes the table reports, in its units.
struct ErrorMagnitudes {
  std::vector<double> rot_deg, trans_cm, tau_ms, scale_percent;

  void Add(const Eigen::VectorXd& e) {
    rot_deg.push_back(e.head<3>().norm() / kDeg);
    trans_cm.push_back(100.0 * e.segment<3>(3).norm());
    tau_ms.push_back(1e3 * std::abs(e[6]));
    scale_percent.push_back(100.0 * std::abs(e[7]));
  }
};

// Errors an efficient unbiased estimator would make: kDrawsPerTrial draws from every trial's
// Cramer-Rao covariance.
ErrorMagnitudes BoundErrors(const std::vector<Trial>& trials) {
  constexpr int kDrawsPerTrial = 200;
  radcal::sim::Random rng(4242);
  ErrorMagnitudes bound;
  for (const Trial& trial : trials) {
    if (!trial.ok) continue;
    const Eigen::LLT<Eigen::MatrixXd> llt(trial.crb);
    if (llt.info() != Eigen::Success) continue;
    for (int d = 0; d < kDrawsPerTrial; ++d) {
      Eigen::VectorXd z(kDim);
      for (int p = 0; p < kDim; ++p) z[p] = rng.Gaussian(1.0);
      bound.Add(llt.matrixL() * z);
    }
  }
  return bound;
}

double Quantile(std::vector<double> values, double q) {
  if (values.empty()) return std::nan("");
  std::sort(values.begin(), values.end());
  const double position = q * static_cast<double>(values.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(position);
  const std::size_t hi = std::min(lo + 1, values.size() - 1);
  return values[lo] + (position - static_cast<double>(lo)) * (values[hi] - values[lo]);
}

const char* Name(TrajectoryProfile profile) {
  return radcal::sim::ToString(profile);
}
const char* Name(RadarResidualKind kind) {
  return radcal::calib::ToString(kind);
}

// Runs `count` jobs on `threads` threads; job i gets index i.
template <typename Job>
void ParallelFor(int count, int threads, const Job& job) {
  std::atomic<int> next{0};
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) {
    pool.emplace_back([&] {
      for (int i = next++; i < count; i = next++) job(i);
    });
  }
  for (std::thread& thread : pool) thread.join();
}

void RunCell(TrajectoryProfile profile, double radar_sigma, double doppler_sigma,
             double corner_sigma, const Settings& settings) {
  std::vector<std::vector<Trial>> trials(
      settings.residuals.size(), std::vector<Trial>(static_cast<std::size_t>(settings.trials)));
  ParallelFor(settings.trials, settings.threads, [&](int i) {
    const std::uint64_t seed = 1000 + static_cast<std::uint64_t>(i);
    const radcal::sim::Scenario scenario = radcal::sim::GenerateScenario(
        ScenarioFor(profile, seed, settings, doppler_sigma, corner_sigma));
    for (std::size_t k = 0; k < settings.residuals.size(); ++k) {
      trials[k][static_cast<std::size_t>(i)] = RunTrial(scenario, settings.residuals[k], settings);
    }
  });
  for (std::size_t k = 0; k < settings.residuals.size(); ++k) {
    ErrorMagnitudes errors;
    std::vector<double> nees, time;
    Eigen::VectorXd sq = Eigen::VectorXd::Zero(kDim), crb = Eigen::VectorXd::Zero(kDim);
    int ok = 0;
    for (const Trial& t : trials[k]) {
      time.push_back(t.pipeline_time_s);
      if (!t.ok) continue;
      ++ok;
      errors.Add(t.error);
      nees.push_back(t.nees);
      sq += t.error.cwiseAbs2();
      crb += t.crb.diagonal();
    }
    const double n = std::max(ok, 1);
    const Eigen::VectorXd rmse = (sq / n).cwiseSqrt();
    const Eigen::VectorXd root_crb = (crb / n).cwiseSqrt();
    double mean_nees = 0.0;
    for (double v : nees) mean_nees += v / n;
    std::printf(
        "| %s | %.2f (%.3f) | %.1f | %s | %.3f / %.3f | %.2f / %.2f | %.2f / %.2f | %.3f / %.3f | "
        "%.2f | %d/%d | %.2f |\n",
        Name(profile), radar_sigma, doppler_sigma, corner_sigma, Name(settings.residuals[k]),
        Quantile(errors.rot_deg, 0.5), Quantile(errors.rot_deg, 0.95),
        Quantile(errors.trans_cm, 0.5), Quantile(errors.trans_cm, 0.95),
        Quantile(errors.tau_ms, 0.5), Quantile(errors.tau_ms, 0.95),
        Quantile(errors.scale_percent, 0.5), Quantile(errors.scale_percent, 0.95), mean_nees,
        settings.trials - ok, settings.trials, Quantile(time, 0.5));
    const ErrorMagnitudes bound = BoundErrors(trials[k]);
    std::printf(
        "|   | bound (CRB draws) |  |  | %.3f / %.3f | %.2f / %.2f | %.2f / %.2f | %.3f / %.3f | | "
        "| |\n",
        Quantile(bound.rot_deg, 0.5), Quantile(bound.rot_deg, 0.95), Quantile(bound.trans_cm, 0.5),
        Quantile(bound.trans_cm, 0.95), Quantile(bound.tau_ms, 0.5), Quantile(bound.tau_ms, 0.95),
        Quantile(bound.scale_percent, 0.5), Quantile(bound.scale_percent, 0.95));
    std::printf("|   | RMSE / sqrt(CRB) |  |  |");
    std::string ratios;
    for (int p = 0; p < kDim; ++p) {
      char buffer[48];
      std::snprintf(buffer, sizeof(buffer), " %s %.2f", kNames[p], rmse[p] / root_crb[p]);
      ratios += buffer;
    }
    std::printf("%s | | | | | | | |\n", ratios.c_str());
    std::fflush(stdout);
  }
}

void RunVehicle(const Settings& settings) {
  int degenerate_without = 0, ok_with = 0;
  std::vector<double> height_sigma, height_error, nees_with, nees_bound;
  // |error| / stddev per parameter, the stddev reported and the stddev of the bound.
  std::vector<std::vector<double>> z_with(kDim - 1), z_bound(kDim - 1);
  std::mutex mutex;
  ParallelFor(settings.vehicle_trials, settings.threads, [&](int i) {
    const radcal::sim::Scenario scenario = radcal::sim::GenerateScenario(ScenarioFor(
        TrajectoryProfile::kVehicle, 5000 + static_cast<std::uint64_t>(i), settings, 0.05, 0.1));
    radcal::calib::CalibrationOptions options;
    options.batch.metric = true;
    options.batch.knot_spacing = radcal::DurationFromSeconds(settings.knot_spacing_s);
    const auto without =
        radcal::calib::Calibrate(scenario.radar_frames, scenario.camera_poses, options);
    // A prior 3 cm / 5 deg off the truth, with the thesis' 0.1 m / 30 deg sigmas.
    radcal::sim::Random rng(77 + static_cast<std::uint64_t>(i));
    radcal::calib::ExtrinsicPrior prior;
    prior.T_cr.R = radcal::geometry::ExpSO3<double>(
                       Eigen::Vector3d(5.0 * kDeg * rng.Gaussian(1.0) / std::sqrt(3.0),
                                       5.0 * kDeg * rng.Gaussian(1.0) / std::sqrt(3.0),
                                       5.0 * kDeg * rng.Gaussian(1.0) / std::sqrt(3.0))) *
                   scenario.truth.T_cr.R;
    prior.T_cr.t = scenario.truth.T_cr.t +
                   Eigen::Vector3d(rng.Gaussian(0.03), rng.Gaussian(0.03), rng.Gaussian(0.03));
    options.batch.prior = prior;
    const auto with =
        radcal::calib::Calibrate(scenario.radar_frames, scenario.camera_poses, options);
    const CalibrationResult bound = BoundAtTruth(scenario, options.batch, with);
    std::lock_guard lock(mutex);
    if (without.result.status == CalibrationStatus::kDegenerate) ++degenerate_without;
    if (with.result.ok() && with.result.has_covariance) {
      ++ok_with;
      height_sigma.push_back(100.0 * with.result.stddev.segment<3>(3).maxCoeff());
      height_error.push_back(100.0 *
                             (with.result.parameters.T_cr.t - scenario.truth.T_cr.t).norm());
      const Eigen::VectorXd e = ErrorOf(with.result.parameters, TruthOf(scenario));
      const Eigen::MatrixXd c = with.result.covariance.topLeftCorner(kDim - 1, kDim - 1);
      nees_with.push_back(e.head(kDim - 1).dot(c.ldlt().solve(e.head(kDim - 1))));
      for (int p = 0; p < kDim - 1; ++p) {
        z_with[static_cast<std::size_t>(p)].push_back(std::abs(e[p]) / std::sqrt(c(p, p)));
      }
      if (bound.has_covariance) {
        const Eigen::MatrixXd b = bound.covariance.topLeftCorner(kDim - 1, kDim - 1);
        nees_bound.push_back(e.head(kDim - 1).dot(b.ldlt().solve(e.head(kDim - 1))));
        for (int p = 0; p < kDim - 1; ++p) {
          z_bound[static_cast<std::size_t>(p)].push_back(std::abs(e[p]) / std::sqrt(b(p, p)));
        }
      }
    }
  });
  std::printf(
      "\nvehicle (metric, %d trials): degenerate without prior %d/%d; with prior ok %d/%d, "
      "largest translation stddev median %.1f cm, translation error median %.1f cm, NEES (7) "
      "median %.1f\n",
      settings.vehicle_trials, degenerate_without, settings.vehicle_trials, ok_with,
      settings.vehicle_trials, Quantile(height_sigma, 0.5), Quantile(height_error, 0.5),
      Quantile(nees_with, 0.5));
  std::printf("vehicle with prior, median |error| / stddev:");
  for (int p = 0; p < kDim - 1; ++p) {
    std::printf(" %s %.2f", kNames[p], Quantile(z_with[static_cast<std::size_t>(p)], 0.5));
  }
  std::printf(
      "\nvehicle with prior, against the bound (%zu trials): NEES (7) median %.1f, "
      "median |error| / bound stddev:",
      nees_bound.size(), Quantile(nees_bound, 0.5));
  for (int p = 0; p < kDim - 1; ++p) {
    std::printf(" %s %.2f", kNames[p], Quantile(z_bound[static_cast<std::size_t>(p)], 0.5));
  }
  std::printf("\n");
}

std::vector<std::string> Split(const std::string& text) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t comma = text.find(',', start);
    parts.push_back(text.substr(start, comma - start));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return parts;
}

bool Parse(int argc, char** argv, Settings* settings) {
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string key = argv[i];
    const std::string value = argv[i + 1];
    if (key == "--trials") {
      settings->trials = std::atoi(value.c_str());
    } else if (key == "--duration") {
      settings->duration_s = std::atof(value.c_str());
    } else if (key == "--knot-spacing") {
      settings->knot_spacing_s = std::atof(value.c_str());
    } else if (key == "--threads") {
      settings->threads = std::max(1, std::atoi(value.c_str()));
    } else if (key == "--outliers") {
      settings->outlier_fraction = std::atof(value.c_str());
    } else if (key == "--multipath-share") {
      settings->multipath_share = std::atof(value.c_str());
    } else if (key == "--vehicle-trials") {
      settings->vehicle_trials = std::atoi(value.c_str());
    } else if (key == "--profiles") {
      settings->profiles.clear();
      for (const std::string& name : Split(value)) {
        if (name == "handheld")
          settings->profiles.push_back(TrajectoryProfile::kHandheld);
        else if (name == "agile")
          settings->profiles.push_back(TrajectoryProfile::kAgile);
        else
          return false;
      }
    } else if (key == "--residuals") {
      settings->residuals.clear();
      for (const std::string& name : Split(value)) {
        if (name == "doppler")
          settings->residuals.push_back(RadarResidualKind::kDoppler);
        else if (name == "ego_velocity")
          settings->residuals.push_back(RadarResidualKind::kEgoVelocity);
        else
          return false;
      }
    } else if (key == "--radar-sigmas") {
      settings->radar_sigmas.clear();
      for (const std::string& v : Split(value))
        settings->radar_sigmas.push_back(std::atof(v.c_str()));
    } else if (key == "--corner-sigmas") {
      settings->corner_sigmas.clear();
      for (const std::string& v : Split(value))
        settings->corner_sigmas.push_back(std::atof(v.c_str()));
    } else {
      return false;
    }
  }
  return (argc % 2) == 1 && settings->trials >= 0 && settings->duration_s > 0.0;
}

}  // namespace

int main(int argc, char** argv) {
  Settings settings;
  if (!Parse(argc, argv, &settings)) {
    std::fprintf(
        stderr,
        "usage: %s [--trials N] [--duration S] [--knot-spacing S] [--threads N]\n"
        "          [--profiles handheld,agile] [--residuals doppler,ego_velocity]\n"
        "          [--radar-sigmas 0.05,0.2] [--corner-sigmas 0.1,0.4] [--vehicle-trials N]\n"
        "          [--outliers FRACTION] [--multipath-share SHARE]\n",
        argv[0]);
    return 2;
  }
  if (settings.trials == 0) settings.profiles.clear();
  std::printf(
      "calibration accuracy: %d trials per cell, %.0f s windows, %.0f ms knots, unknown "
      "scale, no initial guess\n\n",
      settings.trials, settings.duration_s, 1e3 * settings.knot_spacing_s);
  std::printf(
      "| trajectory | sigma_r m/s (Doppler m/s) | sigma_c px | residual | rot deg med / p95 | "
      "trans cm med / p95 | tau ms med / p95 | scale %% med / p95 | mean NEES (8) | not ok | "
      "median pipeline s |\n|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (TrajectoryProfile profile : settings.profiles) {
    for (double radar_sigma : settings.radar_sigmas) {
      const double doppler_sigma = DopplerSigmaFor(profile, radar_sigma, settings);
      for (double corner_sigma : settings.corner_sigmas) {
        RunCell(profile, radar_sigma, doppler_sigma, corner_sigma, settings);
      }
    }
  }
  if (settings.vehicle_trials > 0) RunVehicle(settings);
  return 0;
}
