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
// An optional mounting knock (mounting_knock.hpp) changes T_cr at one instant: the radar frames
// measured from then on see the knocked mounting, and everything else (trajectory, scene, camera
// poses, the radar frames before the knock) is bit for bit what the same options without the
// knock give, since the knock draws from a stream of its own and the scene is built around the
// radar path of the initial mounting.
//
// A recording need not be held in memory: ScenarioGenerator produces the same radar frames and
// camera poses in time order, a stretch of camera-clock time at a time, so an hour is written
// while it is generated with the memory of one stretch (the scene re-samples the trajectory when
// it needs the path instead of storing it). GenerateScenario is the generator run over the whole
// duration at once.
//
// A 60 s scenario takes well under a second to generate (Release build).
#pragma once

#include <cstddef>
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
#include "radcal/sim/mounting_knock.hpp"
#include "radcal/sim/radar_simulator.hpp"
#include "radcal/sim/random.hpp"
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
  /// A change of the radar mounting during the recording; at_s must lie inside (0, duration_s).
  std::optional<MountingKnock> knock;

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
  /// With ScenarioOptions::knock: when it happened and the mounting after it (T_cr above is the
  /// mounting before).
  std::optional<KnockedMounting> knock;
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

/// The radar frames and camera poses of one stretch [begin_s, end_s) of camera-clock seconds after
/// the start: radar frames by their measurement instant on the camera clock, camera poses by their
/// stamp (instants in seconds before they are rounded to the nanosecond, so a frame a fraction of
/// a nanosecond before end_s may carry the Timestamp of end_s itself).
struct ScenarioChunk {
  double begin_s = 0.0;
  double end_s = 0.0;
  std::vector<RadarFrame> radar_frames;
  std::vector<RadarFrameTruth> radar_truth;  // parallel to radar_frames
  std::vector<StampedPose> camera_poses;
  /// Checkerboard mode: camera instants of the stretch without a pose.
  std::size_t camera_frames_without_pose = 0;
};

/// A scenario produced in time order, stretch by stretch. The construction draws the truth and
/// builds the scene; each GenerateUntil then simulates the next stretch. The chunks, concatenated,
/// are exactly GenerateScenario's frames and poses, however the duration is cut. The generator
/// keeps references into itself, so it can be neither copied nor moved.
class ScenarioGenerator {
 public:
  /// Asserts options.IsValid(nullptr); check it first for options from outside.
  explicit ScenarioGenerator(const ScenarioOptions& options);
  ScenarioGenerator(const ScenarioGenerator&) = delete;
  ScenarioGenerator& operator=(const ScenarioGenerator&) = delete;
  ~ScenarioGenerator();

  const ScenarioOptions& options() const { return options_; }
  /// Complete from construction on (T_ws included).
  const ScenarioTruth& truth() const { return truth_; }
  const SensorRig& rig() const { return rig_; }
  const Scene& scene() const { return scene_; }

  /// Camera-clock seconds after the start up to which frames have been produced.
  double generated_until_s() const { return generated_until_s_; }
  /// True once the whole duration has been produced.
  bool done() const { return generated_until_s_ >= options_.duration_s; }

  /// The stretch [generated_until_s(), min(end_s, duration_s)); empty once done().
  ScenarioChunk GenerateUntil(double end_s);

 private:
  ScenarioOptions options_;
  ScenarioTruth truth_;
  SensorRig rig_;
  Scene scene_;
  Random radar_rng_;
  Random camera_rng_;
  std::optional<RadarSimulator> radar_;
  std::optional<CameraSimulator> camera_;
  double generated_until_s_ = 0.0;
};

/// The whole scenario at once. Asserts options.IsValid(nullptr); check it first for options from
/// outside.
Scenario GenerateScenario(const ScenarioOptions& options);

}  // namespace radcal::sim
