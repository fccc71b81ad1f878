// CameraSimulator: the camera egomotion T_wc that a tracker would report for the simulated rig.
//
// Poses are produced at the camera's own instants t_j = start + j / rate (camera clock, no offset)
// and expressed in a world frame w that is neither the scene frame nor gravity aligned nor the
// first camera pose: docs/conventions.md says a calibrator may assume nothing about w. Positions
// are in camera units, metric length = scale x camera length, so a metric tracker has scale 1. Two
// sources:
//   kTruth           T_wc = T_ws T_sc(t_j) with T_ws a random rigid transform, optionally perturbed
//                    (rotation: Exp(n) R_wc, n ~ N(0, sigma^2 I) in w; translation: + N(0, sigma^2
//                    I) metres, before the division by the scale);
//   kCheckerboardPnp thesis 5.6.1: a checkerboard (12 x 10 squares of 9.9 cm by default) stands
//   ahead
//                    of the camera's rest pose; its inner corners are projected through a pinhole
//                    camera, Gaussian pixel noise is added, and the product's PnP
//                    (fiducial::PnpSolver) recovers the pose, so w is the board frame (x along the
//                    columns, y along the rows, z into the board) and the pose noise is what the
//                    pixel noise implies. An unknown scale is simulated as the thesis does: the
//                    tracker is told a square size of square_size_m / scale. A frame in which the
//                    whole board (its outer edge) is not inside the image gives no pose.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "radcal/core/stamped_pose.hpp"
#include "radcal/geometry/se3.hpp"
#include "radcal/sim/random.hpp"
#include "radcal/sim/sensor_rig.hpp"

namespace radcal::sim {

enum class CameraPoseSource { kTruth, kCheckerboardPnp };

/// Distortion-free pinhole camera [px].
struct PinholeIntrinsics {
  int width_px = 640;
  int height_px = 480;
  double fx_px = 500.0;
  double fy_px = 500.0;
  double cx_px = 319.5;
  double cy_px = 239.5;
};

struct CheckerboardOptions {
  /// Squares along the board's x (columns) and y (rows); the inner corners are one fewer each way.
  int squares_x = 12;
  int squares_y = 10;
  double square_size_m = 0.099;
  /// Distance of the board centre along the optical axis of the camera's rest pose [m].
  double distance_m = 3.0;
  /// Standard deviation of the Gaussian noise on each corner coordinate [px].
  double corner_sigma_px = 0.2;
  /// The outer edge of the board must stay this far inside the image [px].
  double min_margin_px = 2.0;
};

struct CameraSimulatorOptions {
  double rate_hz = 30.0;
  CameraPoseSource source = CameraPoseSource::kTruth;
  /// kTruth: pose noise standard deviations [rad], [m].
  double rotation_sigma_rad = 0.0;
  double translation_sigma_m = 0.0;
  /// kTruth: each component of the random world translation is uniform in [-max, max] [m].
  double world_max_translation_m = 20.0;
  /// kCheckerboardPnp.
  PinholeIntrinsics intrinsics;
  CheckerboardOptions board;

  bool IsValid(std::string* error) const;
};

struct SimulatedCamera {
  std::vector<StampedPose> poses;
  /// The world of the poses from the scene frame, metric: p_w = (R_ws p_s + t_ws), then / scale.
  geometry::SE3<double> T_ws;
  /// kCheckerboardPnp: camera instants at which the board was not fully in view or PnP failed.
  std::size_t frames_without_pose = 0;
};

/// Inner corners of the board in its own frame for a square size [m]: (i s, j s, 0), i fastest.
std::vector<Eigen::Vector3d> CheckerboardCorners(const CheckerboardOptions& board,
                                                 double square_size_m);

/// The camera poses of a scenario in time order, a stretch of camera-clock time at a time, so that
/// a recording of any length can be written while it is generated. The poses, and every draw from
/// `rng`, are the same however the time is cut into stretches: SimulateCamera is one stretch.
class CameraSimulator {
 public:
  /// Draws the world frame (kTruth) from `rng` or places the board (kCheckerboardPnp). `rig` and
  /// `rng` are kept by reference and must outlive the simulator.
  CameraSimulator(const CameraSimulatorOptions& options, const SensorRig& rig, double scale,
                  Random& rng);

  /// The world of the poses from the scene frame (SimulatedCamera::T_ws).
  const geometry::SE3<double>& T_ws() const { return T_ws_; }

  /// Appends to `out->poses` the poses after those already produced whose camera instants lie
  /// before start + end_s, and adds the instants without a pose to `out->frames_without_pose`.
  void SimulateUntil(double end_s, SimulatedCamera* out);

 private:
  CameraSimulatorOptions options_;
  const SensorRig& rig_;
  double scale_;
  Random& rng_;
  geometry::SE3<double> T_ws_;
  std::size_t next_frame_ = 0;
};

/// Poses at camera instants in [start, start + duration_s).
SimulatedCamera SimulateCamera(const CameraSimulatorOptions& options, const SensorRig& rig,
                               double duration_s, double scale, Random& rng);

}  // namespace radcal::sim
