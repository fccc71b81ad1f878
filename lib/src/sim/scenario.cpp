#include "radcal/sim/scenario.hpp"

#include <cassert>
#include <cmath>
#include <numbers>
#include <utility>

namespace radcal::sim {
namespace {

// Stream ids of the scenario's random components (Random::Fork).
enum Stream : std::uint64_t {
  kTrajectoryStream = 1,
  kSceneStream = 2,
  kMountingStream = 3,
  kCalibrationStream = 4,
  kRadarStream = 5,
  kCameraStream = 6,
};

// Rig height above the floor or the ground [m]: a hand-held rig at chest height, a car's camera.
constexpr double kHandheldHeightM = 1.3;
constexpr double kVehicleHeightM = 1.4;

bool Fail(std::string* error, const std::string& message) {
  if (error) *error = message;
  return false;
}

/// Radar positions every 20 ms over the data set, padded by the time offset. Between two samples
/// the path strays from their bounding box by at most |a| (10 ms)^2 / 2 < 1 mm.
std::vector<Eigen::Vector3d> SampleRadarPath(const SensorRig& rig, double duration_s,
                                             double pad_s) {
  std::vector<Eigen::Vector3d> path;
  const double step_s = 0.02;
  for (double t_s = -pad_s; t_s <= duration_s + pad_s; t_s += step_s) {
    path.push_back(rig.RadarState(rig.start() + DurationFromSeconds(t_s)).T_sx.t);
  }
  return path;
}

}  // namespace

ScenarioOptions ScenarioOptions::ForProfile(TrajectoryProfile profile, std::uint64_t seed) {
  ScenarioOptions options;
  options.profile = profile;
  options.seed = seed;
  if (profile == TrajectoryProfile::kVehicle) {
    options.radar.max_range_m = 60.0;
    // Pedestrians and cars crossing the lot.
    options.radar.min_object_radial_speed_mps = 0.5;
    options.radar.max_object_radial_speed_mps = 10.0;
  }
  return options;
}

bool ScenarioOptions::IsValid(std::string* error) const {
  if (!(duration_s > 0.0 && duration_s <= 3600.0)) {
    return Fail(error, "scenario.duration_s must be in (0, 3600]");
  }
  if (!metric) {
    if (scale && !(*scale > 0.0 && std::isfinite(*scale))) {
      return Fail(error, "scenario.scale must be finite and > 0");
    }
    if (!scale && !(min_scale > 0.0 && max_scale >= min_scale && std::isfinite(max_scale))) {
      return Fail(error, "scenario scale range must satisfy 0 < min_scale <= max_scale");
    }
  }
  if (time_offset_s && !(std::abs(*time_offset_s) <= 10.0)) {
    return Fail(error, "scenario.time_offset_s must be within +-10 s");
  }
  if (!time_offset_s && !(max_abs_time_offset_s >= 0.0 && max_abs_time_offset_s <= 10.0)) {
    return Fail(error, "scenario.max_abs_time_offset_s must be in [0, 10]");
  }
  if (heading_rad && !std::isfinite(*heading_rad)) {
    return Fail(error, "scenario.heading_rad must be finite");
  }
  if (profile == TrajectoryProfile::kVehicle &&
      camera.source == CameraPoseSource::kCheckerboardPnp) {
    return Fail(error,
                "the checkerboard pose source needs a board in view, which a vehicle driving a "
                "figure-eight does not keep; use the truth pose source");
  }
  if (duration_s * radar.rate_hz < 3.0 || duration_s * camera.rate_hz < 3.0) {
    return Fail(error, "scenario.duration_s must span at least three radar and camera frames");
  }
  std::string sub;
  if (!mounting.IsValid(&sub) || !room.IsValid(&sub) || !parking_lot.IsValid(&sub) ||
      !radar.IsValid(&sub) || !camera.IsValid(&sub)) {
    return Fail(error, sub);
  }
  return true;
}

Scenario GenerateScenario(const ScenarioOptions& options) {
  assert(options.IsValid(nullptr));
  const Random root(options.seed);
  Random trajectory_rng = root.Fork(kTrajectoryStream);
  Random scene_rng = root.Fork(kSceneStream);
  Random mounting_rng = root.Fork(kMountingStream);
  Random calibration_rng = root.Fork(kCalibrationStream);
  Random radar_rng = root.Fork(kRadarStream);
  Random camera_rng = root.Fork(kCameraStream);

  const bool vehicle = options.profile == TrajectoryProfile::kVehicle;
  TrajectoryOptions trajectory_options;
  trajectory_options.profile = options.profile;
  trajectory_options.center_s_m =
      Eigen::Vector3d(0.0, 0.0, vehicle ? kVehicleHeightM : kHandheldHeightM);
  const double drawn_heading = trajectory_rng.Uniform(0.0, 2.0 * std::numbers::pi);
  trajectory_options.heading_rad = options.heading_rad.value_or(drawn_heading);
  Trajectory trajectory = Trajectory::Generate(trajectory_options, trajectory_rng);

  ScenarioTruth truth;
  truth.profile = options.profile;
  truth.seed = options.seed;
  truth.T_cr = DrawMounting(options.mounting, mounting_rng);
  const double drawn_offset_s =
      calibration_rng.Uniform(-options.max_abs_time_offset_s, options.max_abs_time_offset_s);
  truth.time_offset = DurationFromSeconds(options.time_offset_s.value_or(drawn_offset_s));
  const double drawn_scale = calibration_rng.LogUniform(options.min_scale, options.max_scale);
  truth.scale = options.metric ? 1.0 : options.scale.value_or(drawn_scale);

  Scenario scenario{options, truth, SensorRig(std::move(trajectory), truth.T_cr, options.start),
                    Scene{}, {},    {},
                    {},      0};
  const std::vector<Eigen::Vector3d> path = SampleRadarPath(
      scenario.rig, options.duration_s, std::abs(ToSeconds(truth.time_offset)) + 0.5);
  scenario.scene = vehicle ? GenerateParkingLot(options.parking_lot, path, scene_rng)
                           : GenerateRoom(options.room, path, scene_rng);

  SimulatedRadar radar = SimulateRadar(options.radar, scenario.scene, scenario.rig,
                                       options.duration_s, truth.time_offset, radar_rng);
  scenario.radar_frames = std::move(radar.frames);
  scenario.radar_truth = std::move(radar.truth);

  SimulatedCamera camera =
      SimulateCamera(options.camera, scenario.rig, options.duration_s, truth.scale, camera_rng);
  scenario.camera_poses = std::move(camera.poses);
  scenario.camera_frames_without_pose = camera.frames_without_pose;
  scenario.truth.T_ws = camera.T_ws;
  return scenario;
}

}  // namespace radcal::sim
