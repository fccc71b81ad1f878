#include "radcal/sim/radar_simulator.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <numbers>
#include <numeric>

#include "radcal/core/result.hpp"

namespace radcal::sim {
namespace {

/// Unit direction of (azimuth, elevation), thesis eq. 5.2.
Eigen::Vector3d Direction(double azimuth_rad, double elevation_rad) {
  const double ce = std::cos(elevation_rad);
  return {std::sin(azimuth_rad) * ce, std::cos(azimuth_rad) * ce, std::sin(elevation_rad)};
}

/// A scatterer inside the field of view at one frame.
struct Visible {
  std::size_t scatterer;
  Eigen::Vector3d u_r;  // true unit direction in r
  double range_m;
  double azimuth_rad;
  double elevation_rad;
  double snr_db;
  bool detected;
};

/// One reported point before noise on its geometry: where it is seen and its Doppler.
struct Return {
  double range_m;
  double azimuth_rad;
  double elevation_rad;
  double doppler_mps;  // noise free
  double snr_db;
  PointLabel label;
};

class FrameSimulator {
 public:
  FrameSimulator(const RadarSimulatorOptions& options, const Scene& scene, Random& rng)
      : options_(options), scene_(scene), rng_(rng) {}

  /// Points and labels of one frame for a radar at `T_sr` moving at v_r.
  void Simulate(const geometry::SE3<double>& T_sr, const Eigen::Vector3d& v_r, RadarFrame* frame,
                std::vector<PointLabel>* labels) {
    FindVisible(T_sr);
    std::vector<Return> returns = StaticReturns(v_r);
    AddOutliers(v_r, &returns);
    Report(returns, frame, labels);
  }

 private:
  void FindVisible(const geometry::SE3<double>& T_sr) {
    visible_.clear();
    const Eigen::Matrix3d R_rs = T_sr.R.transpose();
    for (std::size_t i = 0; i < scene_.scatterers.size(); ++i) {
      const Eigen::Vector3d p_r = R_rs * (scene_.scatterers[i].p_s_m - T_sr.t);
      const double range = p_r.norm();
      if (range < options_.min_range_m || range > options_.max_range_m) continue;
      const double azimuth = std::atan2(p_r.x(), p_r.y());
      const double elevation = std::asin(std::clamp(p_r.z() / range, -1.0, 1.0));
      if (std::abs(azimuth) > options_.max_azimuth_rad ||
          std::abs(elevation) > options_.max_elevation_rad) {
        continue;
      }
      const double snr = options_.snr_at_1m_db + scene_.scatterers[i].rcs_dbsm -
                         40.0 * std::log10(range) + rng_.Gaussian(options_.snr_fading_sigma_db);
      const bool lottery = rng_.Bernoulli(options_.detection_probability);
      visible_.push_back(
          {i, p_r / range, range, azimuth, elevation, snr, lottery && snr >= options_.min_snr_db});
    }
  }

  std::vector<Return> StaticReturns(const Eigen::Vector3d& v_r) {
    std::vector<std::size_t> detected;
    for (std::size_t i = 0; i < visible_.size(); ++i) {
      if (visible_[i].detected) detected.push_back(i);
    }
    // Frame size T and outlier count: T <= n_static / (1 - f) guarantees T - round(f T) <=
    // n_static.
    const double f = options_.outlier_fraction;
    const auto by_budget = static_cast<std::size_t>(
        std::floor(static_cast<double>(detected.size()) / (1.0 - f) + 1e-9));
    const std::size_t total = std::min(options_.max_points, by_budget);
    n_outliers_ = static_cast<std::size_t>(std::lround(f * static_cast<double>(total)));
    const std::size_t n_static = total - n_outliers_;
    assert(n_static <= detected.size());
    // The budget keeps the strongest returns, as a CFAR list truncated by peak power would.
    std::sort(detected.begin(), detected.end(), [this](std::size_t a, std::size_t b) {
      if (visible_[a].snr_db != visible_[b].snr_db) return visible_[a].snr_db > visible_[b].snr_db;
      return a < b;
    });
    std::vector<Return> returns;
    returns.reserve(total);
    for (std::size_t k = 0; k < n_static; ++k) {
      const Visible& v = visible_[detected[k]];
      returns.push_back({v.range_m, v.azimuth_rad, v.elevation_rad, -v.u_r.dot(v_r), v.snr_db,
                         PointLabel::kStatic});
    }
    return returns;
  }

  void AddOutliers(const Eigen::Vector3d& v_r, std::vector<Return>* returns) {
    const auto n_multipath = visible_.size() >= 2
                                 ? static_cast<std::size_t>(std::lround(
                                       options_.multipath_share * static_cast<double>(n_outliers_)))
                                 : std::size_t{0};
    for (std::size_t k = 0; k < n_outliers_; ++k) {
      if (k < n_multipath && AddMultipath(v_r, returns)) continue;
      AddMovingObject(v_r, returns);
    }
  }

  /// A two-bounce ghost; false when no pair of visible scatterers is separated enough.
  bool AddMultipath(const Eigen::Vector3d& v_r, std::vector<Return>* returns) {
    constexpr int kAttempts = 16;
    for (int attempt = 0; attempt < kAttempts; ++attempt) {
      const Visible& l1 = visible_[rng_.Index(visible_.size())];
      const Visible& l2 = visible_[rng_.Index(visible_.size())];
      const double separation = std::acos(std::clamp(l1.u_r.dot(l2.u_r), -1.0, 1.0));
      if (separation < options_.min_multipath_separation_rad) continue;
      const Eigen::Vector3d p1 = l1.range_m * l1.u_r;
      const Eigen::Vector3d p2 = l2.range_m * l2.u_r;
      const double range = 0.5 * (l1.range_m + (p2 - p1).norm() + l2.range_m);
      if (range > options_.max_range_m) continue;
      // Weaker than a direct return: two bounces, each losing power.
      const double snr = options_.min_snr_db + rng_.Uniform(0.0, 8.0);
      returns->push_back({range, l2.azimuth_rad, l2.elevation_rad,
                          -0.5 * (l1.u_r + l2.u_r).dot(v_r), snr, PointLabel::kMultipath});
      return true;
    }
    return false;
  }

  void AddMovingObject(const Eigen::Vector3d& v_r, std::vector<Return>* returns) {
    const double azimuth = rng_.Uniform(-options_.max_azimuth_rad, options_.max_azimuth_rad);
    const double elevation = rng_.Uniform(-options_.max_elevation_rad, options_.max_elevation_rad);
    const double range = rng_.Uniform(options_.min_range_m, std::min(options_.max_range_m, 20.0));
    const double sign = rng_.Sign();
    const double radial_speed = sign * rng_.Uniform(options_.min_object_radial_speed_mps,
                                                    options_.max_object_radial_speed_mps);
    const double snr = options_.min_snr_db + rng_.Uniform(0.0, 20.0);
    const Eigen::Vector3d u = Direction(azimuth, elevation);
    returns->push_back(
        {range, azimuth, elevation, -u.dot(v_r) + radial_speed, snr, PointLabel::kMovingObject});
  }

  void Report(const std::vector<Return>& returns, RadarFrame* frame,
              std::vector<PointLabel>* labels) {
    struct Measured {
      RadarPoint point;
      double range_m;
      PointLabel label;
    };
    std::vector<Measured> measured;
    measured.reserve(returns.size());
    for (const Return& r : returns) {
      const double range = r.range_m + rng_.Gaussian(options_.range_sigma_m);
      const double azimuth = r.azimuth_rad + rng_.Gaussian(options_.azimuth_sigma_rad);
      const double elevation = r.elevation_rad + rng_.Gaussian(options_.elevation_sigma_rad);
      double doppler = r.doppler_mps + rng_.Gaussian(options_.doppler_sigma_mps);
      if (options_.doppler_ambiguity_mps > 0.0) {
        doppler = WrapDoppler(doppler, options_.doppler_ambiguity_mps);
      }
      const double noise = options_.noise_floor_db + rng_.Gaussian(options_.noise_sigma_db);
      const Eigen::Vector3d p_r = range * Direction(azimuth, elevation);
      RadarPoint point;
      point.x_m = static_cast<float>(p_r.x());
      point.y_m = static_cast<float>(p_r.y());
      point.z_m = static_cast<float>(p_r.z());
      point.doppler_mps = static_cast<float>(doppler);
      point.snr_db = static_cast<float>(r.snr_db);
      point.noise_db = static_cast<float>(noise);
      measured.push_back({point, range, r.label});
    }
    std::stable_sort(measured.begin(), measured.end(),
                     [](const Measured& a, const Measured& b) { return a.range_m < b.range_m; });
    frame->points.clear();
    labels->clear();
    for (const Measured& m : measured) {
      frame->points.push_back(m.point);
      labels->push_back(m.label);
    }
  }

  const RadarSimulatorOptions& options_;
  const Scene& scene_;
  Random& rng_;
  std::vector<Visible> visible_;
  std::size_t n_outliers_ = 0;
};

}  // namespace

bool RadarSimulatorOptions::IsValid(std::string* error) const {
  const double half_pi = 0.5 * std::numbers::pi;
  if (!(rate_hz > 0.0 && rate_hz <= 1000.0))
    return Fail(error, "radar.rate_hz must be in (0, 1000]");
  if (!(max_azimuth_rad > 0.0 && max_azimuth_rad <= std::numbers::pi)) {
    return Fail(error, "radar.max_azimuth_rad must be in (0, pi]");
  }
  if (!(max_elevation_rad > 0.0 && max_elevation_rad <= half_pi)) {
    return Fail(error, "radar.max_elevation_rad must be in (0, pi/2]");
  }
  if (!(min_range_m > 0.0 && max_range_m > min_range_m && std::isfinite(max_range_m))) {
    return Fail(error, "radar ranges must satisfy 0 < min_range_m < max_range_m");
  }
  if (!(detection_probability > 0.0 && detection_probability <= 1.0)) {
    return Fail(error, "radar.detection_probability must be in (0, 1]");
  }
  if (!std::isfinite(snr_at_1m_db) || !std::isfinite(min_snr_db) ||
      !std::isfinite(noise_floor_db)) {
    return Fail(error, "radar SNR and noise levels must be finite");
  }
  for (const double sigma : {snr_fading_sigma_db, noise_sigma_db, range_sigma_m, azimuth_sigma_rad,
                             elevation_sigma_rad, doppler_sigma_mps, stamp_jitter_sigma_s}) {
    if (!(sigma >= 0.0 && std::isfinite(sigma))) {
      return Fail(error, "radar noise standard deviations must be finite and >= 0");
    }
  }
  if (stamp_jitter_sigma_s * rate_hz > 0.1) {
    return Fail(error, "radar.stamp_jitter_sigma_s must stay below a tenth of the frame period");
  }
  if (max_points == 0) return Fail(error, "radar.max_points must be > 0");
  if (!(outlier_fraction >= 0.0 && outlier_fraction <= 0.9)) {
    return Fail(error, "radar.outlier_fraction must be in [0, 0.9]");
  }
  if (!(multipath_share >= 0.0 && multipath_share <= 1.0)) {
    return Fail(error, "radar.multipath_share must be in [0, 1]");
  }
  if (!(min_object_radial_speed_mps >= 0.0 &&
        max_object_radial_speed_mps >= min_object_radial_speed_mps &&
        std::isfinite(max_object_radial_speed_mps))) {
    return Fail(error, "radar object radial speeds must satisfy 0 <= min <= max");
  }
  if (!(min_multipath_separation_rad >= 0.0 && min_multipath_separation_rad < std::numbers::pi)) {
    return Fail(error, "radar.min_multipath_separation_rad must be in [0, pi)");
  }
  if (!(doppler_ambiguity_mps >= 0.0 && std::isfinite(doppler_ambiguity_mps))) {
    return Fail(error, "radar.doppler_ambiguity_mps must be finite and >= 0 (0 disables aliasing)");
  }
  return true;
}

std::size_t RadarFrameTruth::CountStatic() const {
  return static_cast<std::size_t>(std::count(labels.begin(), labels.end(), PointLabel::kStatic));
}

double WrapDoppler(double doppler_mps, double v_max_mps) {
  assert(v_max_mps > 0.0);
  const double span = 2.0 * v_max_mps;
  double wrapped = doppler_mps - span * std::floor((doppler_mps + v_max_mps) / span);
  // Round-off can land exactly on +v_max; the interval is half open.
  if (wrapped >= v_max_mps) wrapped -= span;
  return wrapped;
}

RadarSimulator::RadarSimulator(const RadarSimulatorOptions& options, const Scene& scene,
                               const SensorRig& rig, Duration time_offset, Random& rng)
    : options_(options),
      scene_(scene),
      rig_(rig),
      time_offset_(time_offset),
      rng_(rng),
      period_s_(1.0 / options.rate_hz),
      // The radar's frame clock is not aligned with the camera's: its first frame falls anywhere
      // in the first period.
      phase_s_(rng.Uniform(0.0, period_s_)) {
  assert(options.IsValid(nullptr));
}

void RadarSimulator::SimulateUntil(double end_s, SimulatedRadar* out) {
  FrameSimulator frame_simulator(options_, scene_, rng_);
  for (;; ++next_frame_) {
    const double t_s = phase_s_ + static_cast<double>(next_frame_) * period_s_;
    if (t_s >= end_s) break;
    const Timestamp t_camera = rig_.start() + DurationFromSeconds(t_s);
    const KinematicState state = rig_.RadarState(t_camera);
    RadarFrame frame;
    frame.stamp =
        t_camera - time_offset_ + DurationFromSeconds(rng_.Gaussian(options_.stamp_jitter_sigma_s));
    frame.frame_number = static_cast<std::uint32_t>(next_frame_);
    RadarFrameTruth truth;
    truth.t_camera_clock = t_camera;
    truth.v_r_mps = state.VelocityInBody();
    truth.omega_r_radps = state.omega_x_radps;
    frame_simulator.Simulate(state.T_sx, truth.v_r_mps, &frame, &truth.labels);
    out->frames.push_back(std::move(frame));
    out->truth.push_back(std::move(truth));
  }
}

SimulatedRadar SimulateRadar(const RadarSimulatorOptions& options, const Scene& scene,
                             const SensorRig& rig, double duration_s, Duration time_offset,
                             Random& rng) {
  assert(duration_s > 0.0);
  SimulatedRadar out;
  RadarSimulator(options, scene, rig, time_offset, rng).SimulateUntil(duration_s, &out);
  return out;
}

}  // namespace radcal::sim
