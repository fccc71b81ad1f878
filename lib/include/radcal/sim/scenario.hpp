// Scenario: one complete simulated calibration data set with its ground truth.
//
// GenerateScenario draws, from one seed, a trajectory of the chosen profile, a scene around it, a
// radar mounting T_cr, a time offset tau and a scale s, then simulates the radar frames (radar
// clock) and the camera poses (camera clock, world frame w, camera units). Every random component
// draws from its own stream of the seed (Random::Fork), and every number is computed by code whose
// result does not depend on the platform's standard library, so the same options give the same
// scenario bit for bit. The truth answers what a calibrator is asked for: R_cr and t_cr (p_c = R_cr
// p_r + t_cr), tau (a radar stamp t happened at camera time t + tau), s (metric = s x camera
// length), and the world frame T_ws that a calibrator never needs but a test may check.
//
// A 60 s scenario takes well under a second to generate (Release build).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "radcal/core/radar_frame.hpp"
#include "radcal/core/stamped_pose.hpp"
#include "radcal/core/time.hpp"
#include "radcal/geometry/se3.hpp"
#include "radcal/sim/camera_simulator.hpp"
#include "radcal/sim/mounting.hpp"
#include "radcal/sim/radar_simulator.hpp"
#include "radcal/sim/scene.hpp"
#include "radcal/sim/sensor_rig.hpp"
#include "radcal/sim/trajectory.hpp"

namespace radcal::sim {

struct ScenarioOptions {
  TrajectoryProfile profile = TrajectoryProfile::kHandheld;
  std::uint64_t seed = 1;
  /// Length of the data set on the camera clock [s].
  double duration_s = 60.0;
  /// Camera-clock time of the trajectory's t = 0 (a Unix-epoch-like stamp, 2023-11-14).
  Timestamp start = Timestamp(1'700'000'000'000'000'000);
  /// Metric camera poses (s = 1) or poses of unknown scale.
  bool metric = true;
  /// Unknown-scale mode: the scale s; unset draws it log-uniformly from [min_scale, max_scale].
  std::optional<double> scale;
  double min_scale = 0.25;
  double max_scale = 4.0;
  /// The time offset tau [s]; unset draws it uniformly from [-max_abs, max_abs].
  std::optional<double> time_offset_s;
  double max_abs_time_offset_s = 0.05;
  /// Heading of the rest pose (see TrajectoryOptions); unset draws it uniformly from [0, 2 pi).
  std::optional<double> heading_rad;
  MountingOptions mounting;
  RoomOptions room;
  ParkingLotOptions parking_lot;
  /// Rate, field of view, noise (doppler_sigma_mps, ...), outliers (outlier_fraction, ...).
  RadarSimulatorOptions radar;
  /// Rate, pose source (truth + noise or checkerboard PnP), board, intrinsics.
  CameraSimulatorOptions camera;

  /// A scenario for `profile` with the radar range the scene needs (40 m indoors, 60 m outdoors).
  static ScenarioOptions ForProfile(TrajectoryProfile profile, std::uint64_t seed);

  bool IsValid(std::string* error) const;
};

struct ScenarioTruth {
  TrajectoryProfile profile = TrajectoryProfile::kHandheld;
  std::uint64_t seed = 0;
  geometry::SE3<double> T_cr;
  Duration time_offset{0};
  double scale = 1.0;
  /// World of the camera poses from the scene frame (metric; positions are divided by `scale`).
  geometry::SE3<double> T_ws;
};

struct Scenario {
  ScenarioOptions options;
  ScenarioTruth truth;
  /// The moving rig: RadarState / CameraState at any camera-clock time.
  SensorRig rig;
  Scene scene;
  std::vector<RadarFrame> radar_frames;
  std::vector<RadarFrameTruth> radar_truth;  // parallel to radar_frames
  std::vector<StampedPose> camera_poses;
  /// Checkerboard mode: camera instants without a pose.
  std::size_t camera_frames_without_pose = 0;
};

/// Asserts options.IsValid(nullptr); check it first for options from outside.
Scenario GenerateScenario(const ScenarioOptions& options);

}  // namespace radcal::sim
