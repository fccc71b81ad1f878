#include "radcal/sim/scenario.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <numbers>
#include <utility>

#include "radcal/core/result.hpp"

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
  kKnockStream = 7,
};

// Rig height above the floor or the ground [m]: a hand-held rig at chest height, a car's camera.
constexpr double kHandheldHeightM = 1.3;
constexpr double kVehicleHeightM = 1.4;

/// Radar positions every 20 ms over the data set, padded by the time offset, sampled anew on every
/// visit. Between two samples the path strays from their bounding box by at most |a| (10 ms)^2 / 2
/// < 1 mm. The rig must outlive the path.
ScenePath RadarPath(const SensorRig& rig, double duration_s, double pad_s) {
  return [&rig, duration_s, pad_s](const PathVisitor& visit) {
    const double step_s = 0.02;
    for (double t_s = -pad_s; t_s <= duration_s + pad_s; t_s += step_s) {
      if (!visit(rig.RadarState(rig.start() + DurationFromSeconds(t_s)).T_sx.t)) return;
    }
  };
}

/// The rig on the trajectory drawn from the seed's trajectory stream.
SensorRig DrawRig(const ScenarioOptions& options, const geometry::SE3<double>& T_cr) {
  Random trajectory_rng = Random(options.seed).Fork(kTrajectoryStream);
  const bool vehicle = options.profile == TrajectoryProfile::kVehicle;
  TrajectoryOptions trajectory_options;
  trajectory_options.profile = options.profile;
  trajectory_options.center_s_m =
      Eigen::Vector3d(0.0, 0.0, vehicle ? kVehicleHeightM : kHandheldHeightM);
  const double drawn_heading = trajectory_rng.Uniform(0.0, 2.0 * std::numbers::pi);
  trajectory_options.heading_rad = options.heading_rad.value_or(drawn_heading);
  return SensorRig(Trajectory::Generate(trajectory_options, trajectory_rng), T_cr, options.start);
}

/// Mounting, time offset and scale from their streams; T_ws and the knock come later.
ScenarioTruth DrawTruth(const ScenarioOptions& options) {
  const Random root(options.seed);
  Random mounting_rng = root.Fork(kMountingStream);
  Random calibration_rng = root.Fork(kCalibrationStream);
  ScenarioTruth truth;
  truth.profile = options.profile;
  truth.seed = options.seed;
  truth.T_cr = DrawMounting(options.mounting, mounting_rng);
  const double drawn_offset_s =
      calibration_rng.Uniform(-options.max_abs_time_offset_s, options.max_abs_time_offset_s);
  truth.time_offset = DurationFromSeconds(options.time_offset_s.value_or(drawn_offset_s));
  const double drawn_scale = calibration_rng.LogUniform(options.min_scale, options.max_scale);
  truth.scale = options.metric ? 1.0 : options.scale.value_or(drawn_scale);
  return truth;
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
  if (knock) {
    std::string why;
    if (!knock->IsValid(&why)) return Fail(error, "scenario." + why);
    if (!(knock->at_s < duration_s)) {
      return Fail(error, "scenario.knock.at_s must lie inside the duration, before duration_s");
    }
  }
  std::string sub;
  if (!mounting.IsValid(&sub) || !room.IsValid(&sub) || !parking_lot.IsValid(&sub) ||
      !radar.IsValid(&sub) || !camera.IsValid(&sub)) {
    return Fail(error, sub);
  }
  return true;
}

ScenarioGenerator::ScenarioGenerator(const ScenarioOptions& options)
    : options_(options),
      truth_(DrawTruth(options)),
      rig_(DrawRig(options, truth_.T_cr)),
      radar_rng_(Random(options.seed).Fork(kRadarStream)),
      camera_rng_(Random(options.seed).Fork(kCameraStream)) {
  assert(options.IsValid(nullptr));
  Random scene_rng = Random(options.seed).Fork(kSceneStream);
  const ScenePath path =
      RadarPath(rig_, options.duration_s, std::abs(ToSeconds(truth_.time_offset)) + 0.5);
  scene_ = options.profile == TrajectoryProfile::kVehicle
               ? GenerateParkingLot(options.parking_lot, path, scene_rng)
               : GenerateRoom(options.room, path, scene_rng);
  // After the scene: it is built around the path of the initial mounting, as without the knock.
  if (options.knock) {
    Random knock_rng = Random(options.seed).Fork(kKnockStream);
    truth_.knock = DrawMountingKnock(*options.knock, truth_.T_cr, options.start, knock_rng);
    rig_.SetMountingKnock(truth_.knock->t_camera_clock, truth_.knock->T_cr_after);
  }
  radar_.emplace(options.radar, scene_, rig_, truth_.time_offset, radar_rng_);
  camera_.emplace(options.camera, rig_, truth_.scale, camera_rng_);
  truth_.T_ws = camera_->T_ws();
}

ScenarioGenerator::~ScenarioGenerator() = default;

ScenarioChunk ScenarioGenerator::GenerateUntil(double end_s) {
  ScenarioChunk chunk;
  chunk.begin_s = generated_until_s_;
  chunk.end_s = std::max(chunk.begin_s, std::min(end_s, options_.duration_s));
  if (chunk.end_s > chunk.begin_s) {
    SimulatedRadar radar;
    radar_->SimulateUntil(chunk.end_s, &radar);
    chunk.radar_frames = std::move(radar.frames);
    chunk.radar_truth = std::move(radar.truth);
    SimulatedCamera camera;
    camera_->SimulateUntil(chunk.end_s, &camera);
    chunk.camera_poses = std::move(camera.poses);
    chunk.camera_frames_without_pose = camera.frames_without_pose;
  }
  generated_until_s_ = chunk.end_s;
  return chunk;
}

Scenario GenerateScenario(const ScenarioOptions& options) {
  ScenarioGenerator generator(options);
  ScenarioChunk all = generator.GenerateUntil(options.duration_s);
  return Scenario{options,
                  generator.truth(),
                  generator.rig(),
                  generator.scene(),
                  std::move(all.radar_frames),
                  std::move(all.radar_truth),
                  std::move(all.camera_poses),
                  all.camera_frames_without_pose};
}

}  // namespace radcal::sim
