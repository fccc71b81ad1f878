// RadarSimulator: radar point clouds of a moving rig in a static scene, with what is true about
// them.
//
// Each frame is one instant on the camera clock, t_k = start + phase + k / rate; the radar stamps
// it t_k - tau (+ optional jitter), since a radar measurement stamped t happened at camera time t +
// tau. At t_k every scatterer inside the field of view (|azimuth| <= max, |elevation| <= max, range
// in [min, max]; azimuth = atan2(x, y), elevation = asin(z / range), thesis eq. 5.2) is a
// candidate; its SNR is snr_at_1m + rcs - 40 log10(range) plus Gaussian fading, it must pass the
// SNR gate and a detection lottery, and the strongest survive the per-frame point budget. A static
// detection reports
//   range + n_r, azimuth + n_az, elevation + n_el        (as x, y, z in the radar frame r),
//   doppler = -u . v_r + n_d                             (u the TRUE unit direction),
// with v_r the radar velocity w.r.t. the scene expressed in r, and n_* zero-mean Gaussian noise.
// Outliers make up `outlier_fraction` of each frame's points (rounded):
//   moving objects  a point anywhere in the field of view whose own radial velocity
//                   u . v_object, of magnitude in [min, max] object speed, adds to -u . v_r;
//   multipath       the thesis' two-bounce path radar -> l1 -> l2 -> radar (Fig. 5.3, eq. 5.14)
//                   between two static scatterers: seen along l2, at range (d1 + d2 + d3) / 2,
//                   with doppler -(u1 + u2) . v_r / 2, inconsistent with -u2 . v_r unless u1 ~ u2.
// With doppler_ambiguity_mps = v_max > 0 every Doppler is wrapped into [-v_max, v_max), as a
// radar whose chirp profile cannot resolve faster radial speeds reports it. Points are listed by
// increasing range, as a TI sensor lists range bins. Truth per frame: the measurement instant on
// the camera clock, v_r and omega_r at that instant, and each point's label.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "radcal/core/radar_frame.hpp"
#include "radcal/core/time.hpp"
#include "radcal/sim/random.hpp"
#include "radcal/sim/scene.hpp"
#include "radcal/sim/sensor_rig.hpp"

namespace radcal::sim {

enum class PointLabel : std::uint8_t { kStatic, kMovingObject, kMultipath };

struct RadarSimulatorOptions {
  double rate_hz = 20.0;
  /// Field of view: |azimuth| and |elevation| limits [rad], range limits [m].
  double max_azimuth_rad = 1.047;    // 60 deg
  double max_elevation_rad = 0.349;  // 20 deg
  double min_range_m = 0.3;
  double max_range_m = 40.0;
  /// Probability that a scatterer passing the SNR gate is reported.
  double detection_probability = 0.8;
  /// SNR of a 0 dBsm scatterer at 1 m [dB]; the radar equation takes 40 log10(range) off it.
  double snr_at_1m_db = 60.0;
  /// Gaussian fluctuation of the SNR from frame to frame [dB].
  double snr_fading_sigma_db = 2.0;
  /// Detections below this SNR are not reported [dB].
  double min_snr_db = 8.0;
  /// Reported noise level: mean and standard deviation [dB].
  double noise_floor_db = 45.0;
  double noise_sigma_db = 1.0;
  /// Measurement noise standard deviations.
  double range_sigma_m = 0.03;
  double azimuth_sigma_rad = 0.01;
  double elevation_sigma_rad = 0.02;
  double doppler_sigma_mps = 0.05;
  /// Largest number of points in one frame.
  std::size_t max_points = 64;
  /// Fraction of each frame's points that are outliers, in [0, 0.9].
  double outlier_fraction = 0.1;
  /// Share of the outliers that are multipath ghosts (the rest are moving objects), in [0, 1].
  double multipath_share = 0.5;
  /// Radial speed of a moving object w.r.t. the scene [m/s].
  double min_object_radial_speed_mps = 0.3;
  double max_object_radial_speed_mps = 3.0;
  /// Least angle between the two scatterers of a multipath ghost [rad].
  double min_multipath_separation_rad = 0.35;
  /// Unambiguous Doppler v_max [m/s]; 0 disables aliasing.
  double doppler_ambiguity_mps = 0.0;
  /// Standard deviation of the radar stamp around t_k - tau [s].
  double stamp_jitter_sigma_s = 0.0;

  bool IsValid(std::string* error) const;
};

struct RadarFrameTruth {
  /// When the frame was measured, on the camera clock (= stamp + tau when there is no jitter).
  Timestamp t_camera_clock;
  /// Radar velocity w.r.t. the scene, in r, at t_camera_clock [m/s].
  Eigen::Vector3d v_r_mps = Eigen::Vector3d::Zero();
  /// Radar angular velocity w.r.t. the scene, in r, at t_camera_clock [rad/s].
  Eigen::Vector3d omega_r_radps = Eigen::Vector3d::Zero();
  /// One label per point of the frame, same order.
  std::vector<PointLabel> labels;

  std::size_t CountStatic() const;
};

struct SimulatedRadar {
  std::vector<RadarFrame> frames;
  std::vector<RadarFrameTruth> truth;  // parallel to frames
};

/// Doppler wrapped into [-v_max, v_max) (v_max > 0).
double WrapDoppler(double doppler_mps, double v_max_mps);

/// The radar frames of a scenario in time order, a stretch of camera-clock time at a time, so
/// that a recording of any length can be written while it is generated. The frames, and every
/// draw from `rng`, are the same however the time is cut into stretches: SimulateRadar is one
/// stretch.
class RadarSimulator {
 public:
  /// Draws the phase of the radar's frame clock from `rng`. `scene`, `rig` and `rng` are kept by
  /// reference and must outlive the simulator.
  RadarSimulator(const RadarSimulatorOptions& options, const Scene& scene, const SensorRig& rig,
                 Duration time_offset, Random& rng);

  /// Appends to `out` the frames after those already produced whose measurement instants lie
  /// before start + end_s on the camera clock.
  void SimulateUntil(double end_s, SimulatedRadar* out);

 private:
  RadarSimulatorOptions options_;
  const Scene& scene_;
  const SensorRig& rig_;
  Duration time_offset_;
  Random& rng_;
  double period_s_;
  double phase_s_;
  std::size_t next_frame_ = 0;
};

/// Frames whose measurement instants lie in [start, start + duration_s) on the camera clock.
SimulatedRadar SimulateRadar(const RadarSimulatorOptions& options, const Scene& scene,
                             const SensorRig& rig, double duration_s, Duration time_offset,
                             Random& rng);

}  // namespace radcal::sim
