#include "radcal/daemon/runtime_options.hpp"

#include <cmath>
#include <numbers>
#include <string>

#include "radcal/calib/calibration_json.hpp"

namespace radcal::daemon {

namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

// The prior's defaults of `radcal calibrate --prior` (thesis eq. 5.59 for cars).
constexpr double kDefaultPriorRotationSigmaDeg = 30.0;
constexpr double kDefaultPriorTranslationSigmaM = 0.1;

radar::EgoVelocityOptions EgoVelocityOptionsOf(const RadarEgoVelocity& configured) {
  radar::EgoVelocityOptions options;
  options.min_range_m = configured.min_range_m;
  options.max_range_m = configured.max_range_m;
  options.min_snr_db = configured.min_snr_db;
  switch (configured.model) {
    case EgoVelocityModel::kAuto:
      options.model = radar::EgoVelocityModel::kAuto;
      break;
    case EgoVelocityModel::kSpatial:
      options.model = radar::EgoVelocityModel::kSpatial;
      break;
    case EgoVelocityModel::kPlanar:
      options.model = radar::EgoVelocityModel::kPlanar;
      break;
  }
  options.fit = configured.fit == EgoVelocityFit::kLeastSquares
                    ? radar::EgoVelocityFit::kLeastSquares
                    : radar::EgoVelocityFit::kOrthogonalDistance;
  if (configured.doppler_sigma_mps) options.doppler_sigma_mps = *configured.doppler_sigma_mps;
  options.doppler_ambiguity_mps = configured.doppler_ambiguity_mps;
  options.min_inliers = configured.min_inliers;
  options.min_inlier_ratio = configured.min_inlier_ratio;
  return options;
}

}  // namespace

Result<std::optional<online::CalibrationEstimate>> FactoryCalibrationOf(const DaemonConfig& config,
                                                                        const RadarConfig& radar) {
  const InitialCalibration& initial = radar.initial;
  if (!initial.IsGiven()) return std::optional<online::CalibrationEstimate>();
  online::CalibrationEstimate factory;
  std::optional<double> file_rotation_sigma_deg;
  std::optional<double> file_translation_sigma_m;
  if (!initial.file.empty()) {
    Result<calib::ExtrinsicFile> file = calib::ReadExtrinsicFile(initial.file);
    if (!file.ok()) {
      return Error{file.error().code,
                   "radar " + radar.name + ": initial calibration: " + file.error().message};
    }
    factory.T_cr = file->T_cr;
    factory.time_offset_s = file->time_offset_s.value_or(0.0);
    file_rotation_sigma_deg = file->prior_rotation_sigma_deg;
    file_translation_sigma_m = file->prior_translation_sigma_m;
  } else {
    const auto& q = *initial.quaternion_wxyz;
    const auto& t = *initial.translation_m;
    factory.T_cr.R = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
    factory.T_cr.t = Eigen::Vector3d(t[0], t[1], t[2]);
    factory.time_offset_s = initial.time_offset_s.value_or(0.0);
  }
  const double rotation_sigma_rad =
      kDegToRad * initial.prior_rotation_sigma_deg.value_or(
                      file_rotation_sigma_deg.value_or(kDefaultPriorRotationSigmaDeg));
  const double translation_sigma_m = initial.prior_translation_sigma_m.value_or(
      file_translation_sigma_m.value_or(kDefaultPriorTranslationSigmaM));
  // The time offset of a factory calibration is a guess within the search window.
  const double time_offset_sigma_s = config.recalibration.time_offset_window_s;
  online::Tangent variance;
  variance << Eigen::Vector3d::Constant(rotation_sigma_rad * rotation_sigma_rad),
      Eigen::Vector3d::Constant(translation_sigma_m * translation_sigma_m),
      time_offset_sigma_s * time_offset_sigma_s;
  factory.covariance = variance.asDiagonal();
  factory.scale = 1.0;
  factory.scale_estimated = false;
  return std::optional<online::CalibrationEstimate>(factory);
}

std::optional<ReplayFormat> ReplayFormatFromName(std::string_view name) {
  for (const ReplayFormat format :
       {ReplayFormat::kAuto, ReplayFormat::kCsv, ReplayFormat::kTiUart, ReplayFormat::kTiChunks,
        ReplayFormat::kCandump, ReplayFormat::kRosbag}) {
    if (name == ToString(format)) return format;
  }
  return std::nullopt;
}

replay::RadarLogOptions RadarLogOptionsOf(const RadarConfig& radar) {
  replay::RadarLogOptions options;
  switch (radar.replay.format) {
    case ReplayFormat::kAuto:
      options.format = replay::RadarLogFormat::kAuto;
      break;
    case ReplayFormat::kCsv:
      options.format = replay::RadarLogFormat::kCsv;
      break;
    case ReplayFormat::kTiUart:
      options.format = replay::RadarLogFormat::kTiUart;
      break;
    case ReplayFormat::kTiChunks:
      options.format = replay::RadarLogFormat::kTiChunks;
      break;
    case ReplayFormat::kCandump:
      options.format = replay::RadarLogFormat::kCandump;
      break;
    case ReplayFormat::kRosbag:
      options.format = replay::RadarLogFormat::kRosbag;
      break;
  }
  options.rosbag_topic = radar.replay.topic;
  options.baud_rate = radar.serial.baud_rate;
  options.ti_can.mode =
      radar.can.mode == CanMode::kFd ? can::TiCanMode::kFd : can::TiCanMode::kClassic;
  options.ti_can.sensor_offset = radar.can.sensor_offset;
  return options;
}

Result<RadarChannelOptions> ChannelOptionsOf(const DaemonConfig& config, const RadarConfig& radar) {
  RadarChannelOptions options;
  options.name = radar.name;

  const radar::EgoVelocityOptions ego_velocity = EgoVelocityOptionsOf(radar.ego_velocity);
  options.window.length = config.window.length;
  options.window.ego_velocity = ego_velocity;

  online::ExcitationMonitorOptions& monitor = options.monitor;
  monitor.motion.min_second_axis_rate_radps = config.monitor.min_second_axis_rate_radps;
  monitor.motion.min_direction_spread = config.monitor.min_direction_spread;
  monitor.motion.min_relative_speed = config.monitor.min_relative_speed;
  monitor.min_rms_acceleration_mps2 = config.monitor.min_rms_acceleration_mps2;
  monitor.acceleration_lag = config.monitor.acceleration_lag;
  monitor.min_rms_speed_mps = config.monitor.min_rms_speed_mps;
  monitor.min_span = config.monitor.min_span;
  monitor.min_moving_time = config.monitor.min_moving_time;
  monitor.scale_known = config.camera.metric;

  calib::CalibrationOptions& calibration = options.calibration;
  calibration.batch.knot_spacing = config.window.knot_spacing;
  calibration.batch.time_offset_window_s = config.recalibration.time_offset_window_s;
  calibration.batch.metric = config.camera.metric;
  calibration.batch.radar_residual = config.recalibration.residual == RadarResidual::kDoppler
                                         ? calib::RadarResidualKind::kDoppler
                                         : calib::RadarResidualKind::kEgoVelocity;
  calibration.batch.ego_velocity = ego_velocity;
  calibration.batch.max_iterations = config.recalibration.max_iterations;
  calibration.batch.num_threads = config.recalibration.threads;
  calibration.estimate_doppler_noise = !radar.ego_velocity.doppler_sigma_mps.has_value();
  calibration.static_scene.enabled = config.recalibration.static_scene_check;

  online::CalibrationSupervisorOptions& supervisor = options.supervisor;
  supervisor.gate.max_rotation_stddev_rad = kDegToRad * config.acceptance.max_rotation_stddev_deg;
  supervisor.gate.max_translation_stddev_m = config.acceptance.max_translation_stddev_m;
  supervisor.gate.max_time_offset_stddev_s = config.acceptance.max_time_offset_stddev_s;
  supervisor.gate.min_radar_whitened_rms = config.acceptance.min_radar_whitened_rms;
  supervisor.gate.max_radar_whitened_rms = config.acceptance.max_radar_whitened_rms;
  supervisor.drift.significance = config.drift.significance;
  supervisor.drift.min_rotation_rad = kDegToRad * config.drift.min_rotation_deg;
  supervisor.drift.min_translation_m = config.drift.min_translation_m;
  supervisor.drift.min_time_offset_s = config.drift.min_time_offset_s;
  supervisor.drift.confirmations = config.drift.consecutive_windows;
  supervisor.policy = config.drift.policy == DriftPolicy::kAdopt ? online::AdoptionPolicy::kAdopt
                                                                 : online::AdoptionPolicy::kHold;

  options.cooldown = config.recalibration.cooldown;
  options.min_span = config.window.length;

  Result<std::optional<online::CalibrationEstimate>> factory = FactoryCalibrationOf(config, radar);
  if (!factory.ok()) return factory.error();
  options.factory = std::move(*factory);
  if (options.factory) {
    // The factory calibration is also the prior of every solve: it keeps what a window's motion
    // cannot show (the height of a radar on a car driving on a plane) at the mounting's value.
    calib::ExtrinsicPrior prior;
    prior.T_cr = options.factory->T_cr;
    prior.rotation_sigma_rad = std::sqrt(options.factory->covariance(0, 0));
    prior.translation_sigma_m = std::sqrt(options.factory->covariance(3, 3));
    calibration.batch.prior = prior;
  }
  if (std::string why; !options.IsValid(&why)) {
    return Error{ErrorCode::kInvalidArgument, "radar " + radar.name + ": " + why};
  }
  return options;
}

}  // namespace radcal::daemon
