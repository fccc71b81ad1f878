#include "config_validation.hpp"

#include <string>
#include <vector>

#include "config_table.hpp"
#include "radcal/daemon/config_loader.hpp"

namespace radcal::daemon {
namespace detail {
namespace {

std::string Number(double value) {
  return FormatValue(value);
}

std::string Offset(std::uint32_t offset) {
  return FormatValue(static_cast<std::int64_t>(offset), 3);
}

void CheckCamera(const CameraSection& camera, bool require_recorded_inputs, const Report& report) {
  const std::string source = std::string("camera.source is ") + ToString(camera.source);
  const auto require = [&](bool missing, const std::string& key) {
    if (missing) report(key, {key, "camera.source", "camera"}, "required when " + source);
  };
  require(camera.source == CameraSource::kV4l2 && camera.v4l2.device.empty(), "camera.v4l2.device");
  require(camera.source == CameraSource::kGStreamer && camera.gstreamer.pipeline.empty(),
          "camera.gstreamer.pipeline");
  if (require_recorded_inputs) {
    require(camera.source == CameraSource::kTum && camera.tum.file.empty(), "camera.tum.file");
    require(camera.source == CameraSource::kEuroc && camera.euroc.folder.empty(),
            "camera.euroc.folder");
    require(camera.source == CameraSource::kVideoFile && camera.video_file.path.empty(),
            "camera.video_file.path");
  }
  if (!IsFrameSource(camera.source)) return;
  if (camera.intrinsics.empty()) {
    report("camera.intrinsics", {"camera.intrinsics", "camera.source", "camera"},
           "required when " + source + " (frames need the camera's intrinsics)");
  }
  if (camera.mode == CameraPoseMode::kVo && camera.metric) {
    report("camera.metric", {"camera.metric", "camera.mode", "camera.source", "camera"},
           "monocular visual odometry (camera.mode vo) has an unknown scale: set camera.metric "
           "false, or use a chessboard or apriltag mode");
  }
  const ChessboardTarget& board = camera.chessboard;
  if (camera.mode == CameraPoseMode::kChessboard &&
      board.inner_corners_x % 2 == board.inner_corners_y % 2) {
    report("camera.chessboard.inner_corners_y",
           {"camera.chessboard.inner_corners_y", "camera.chessboard.inner_corners_x", "camera.mode",
            "camera"},
           "one of inner_corners_x (" + std::to_string(board.inner_corners_x) +
               ") and inner_corners_y (" + std::to_string(board.inner_corners_y) +
               ") must be odd and the other even: a board symmetric under a half turn has no "
               "unique corner order");
  }
}

void CheckRadar(const RadarConfig& radar, const std::string& item, bool require_recorded_inputs,
                const Report& report) {
  const std::string p = item + ".";
  if (radar.source == RadarSource::kSerial && radar.serial.device.empty()) {
    report(p + "serial.device", {p + "serial.device", p + "source", item},
           "required when source is serial");
  }
  if (require_recorded_inputs && radar.source == RadarSource::kReplay &&
      radar.replay.file.empty()) {
    report(p + "replay.file", {p + "replay.file", p + "source", item},
           "required when source is replay");
  }
  if (radar.serial.refine_stamps && radar.serial.framing == SerialFraming::kPeopleCounting) {
    report(p + "serial.refine_stamps", {p + "serial.refine_stamps", p + "serial.framing", item},
           "People Counting frames carry no timeCpuCycles counter to refine stamps from");
  }
  const RadarEgoVelocity& ego = radar.ego_velocity;
  if (!(ego.max_range_m > ego.min_range_m)) {
    report(p + "ego_velocity.max_range_m",
           {p + "ego_velocity.max_range_m", p + "ego_velocity.min_range_m", item},
           "must be above ego_velocity.min_range_m (" + Number(ego.min_range_m) + ")");
  }

  const InitialCalibration& initial = radar.initial;
  const std::string q_key = p + "initial.quaternion_wxyz";
  const std::string t_key = p + "initial.translation_m";
  const std::string tau_key = p + "initial.time_offset_s";
  if (initial.quaternion_wxyz && !initial.translation_m) {
    report(t_key, {t_key, q_key, item}, "required with initial.quaternion_wxyz");
  }
  if (initial.translation_m && !initial.quaternion_wxyz) {
    report(q_key, {q_key, t_key, item}, "required with initial.translation_m");
  }
  const bool inline_values =
      initial.quaternion_wxyz || initial.translation_m || initial.time_offset_s;
  if (!initial.file.empty() && inline_values) {
    report(p + "initial.file", {p + "initial.file", q_key, t_key, tau_key, item},
           "give the initial calibration as a file or inline, not both");
  }
  if (initial.file.empty() && initial.time_offset_s && !initial.quaternion_wxyz &&
      !initial.translation_m) {
    report(tau_key, {tau_key, item},
           "needs the inline extrinsic (initial.quaternion_wxyz and initial.translation_m)");
  }
  for (const auto& [given, key] :
       {std::pair{initial.prior_rotation_sigma_deg.has_value(), "initial.prior_sigma.rotation_deg"},
        std::pair{initial.prior_translation_sigma_m.has_value(),
                  "initial.prior_sigma.translation_m"}}) {
    if (given && !initial.IsGiven()) {
      report(p + key, {p + key, item},
             "a prior needs an initial calibration (initial.file or the inline values)");
    }
  }
}

void CheckRadarPairs(const std::vector<RadarConfig>& radars, const Report& report) {
  for (std::size_t j = 0; j < radars.size(); ++j) {
    const RadarConfig& b = radars[j];
    const std::string item = "radars[" + std::to_string(j) + "]";
    for (std::size_t i = 0; i < j; ++i) {
      const RadarConfig& a = radars[i];
      const std::string other = "radars[" + std::to_string(i) + "]";
      if (!b.name.empty() && a.name == b.name) {
        report(item + ".name", {item + ".name", item},
               "duplicate radar name '" + b.name + "' (also " + other + ")");
      }
      if (a.source == RadarSource::kSerial && b.source == RadarSource::kSerial &&
          !b.serial.device.empty() && a.serial.device == b.serial.device) {
        report(item + ".serial.device", {item + ".serial.device", item + ".source", item},
               other + " already reads " + b.serial.device);
      }
      if (a.source == RadarSource::kCan && b.source == RadarSource::kCan &&
          a.can.interface == b.can.interface && a.can.sensor_offset == b.can.sensor_offset) {
        report(item + ".can.sensor_offset",
               {item + ".can.sensor_offset", item + ".can.interface", item + ".source", item},
               other + " already uses sensor offset " + Offset(b.can.sensor_offset) + " on " +
                   b.can.interface + "; radars on one bus need distinct offsets");
      }
    }
  }
}

}  // namespace

void CheckConsistency(const DaemonConfig& config, bool require_recorded_inputs,
                      const Report& report) {
  CheckCamera(config.camera, require_recorded_inputs, report);
  if (config.radars.empty()) report("radars", {"radars"}, "needs at least one radar");
  for (std::size_t i = 0; i < config.radars.size(); ++i) {
    CheckRadar(config.radars[i], "radars[" + std::to_string(i) + "]", require_recorded_inputs,
               report);
  }
  CheckRadarPairs(config.radars, report);
  // Recordings carry their own time base and live sources the host's: the two cannot meet in
  // one window. Checked for the configuration about to run: a file may be meant for a replay
  // whose command line replaces its sources.
  if (require_recorded_inputs && RecordedInputsOf(config) == RecordedInputs::kMixed) {
    report("camera.source", {"camera.source", "camera"},
           std::string("is ") + ToString(config.camera.source) +
               ": recorded and live sources are mixed (a recording's stamps are its own time "
               "base, a live source's the host clock's); record every input or none");
  }
  // An order-4 spline needs four knots inside the window.
  if (config.window.knot_spacing * 4 > config.window.length) {
    report("window.knot_spacing_s", {"window.knot_spacing_s", "window.length_s", "window"},
           "must be at most a quarter of window.length_s (" +
               Number(static_cast<double>(config.window.length.count()) / 1e9) + ")");
  }
  if (config.monitor.min_span > config.window.length) {
    report("monitor.min_span_s", {"monitor.min_span_s", "window.length_s", "monitor"},
           "must not exceed window.length_s (" +
               Number(static_cast<double>(config.window.length.count()) / 1e9) + ")");
  }
  const AcceptanceSection& acceptance = config.acceptance;
  if (!(acceptance.max_radar_whitened_rms > acceptance.min_radar_whitened_rms)) {
    report("acceptance.max_radar_whitened_rms",
           {"acceptance.max_radar_whitened_rms", "acceptance.min_radar_whitened_rms", "acceptance"},
           "must be above acceptance.min_radar_whitened_rms (" +
               Number(acceptance.min_radar_whitened_rms) + ")");
  }
}

}  // namespace detail

std::vector<ConfigError> ValidateDaemonConfig(const DaemonConfig& config,
                                              const ValidationOptions& options) {
  std::vector<ConfigError> errors;
  const detail::Table& table = detail::GetTable();
  for (const auto& def : table.global) {
    if (def.key.type == ConfigType::kRadarList) continue;
    if (std::string problem = detail::CheckValue(def, def.get(config)); !problem.empty()) {
      errors.push_back({"", 0, def.key.path, problem});
    }
  }
  for (std::size_t i = 0; i < config.radars.size(); ++i) {
    for (const auto& def : table.radar) {
      if (std::string problem = detail::CheckValue(def, def.get(config.radars[i]));
          !problem.empty()) {
        errors.push_back({"", 0, "radars[" + std::to_string(i) + "]." + def.key.path, problem});
      }
    }
  }
  detail::CheckConsistency(config, options.require_recorded_inputs,
                           [&errors](const std::string& key, const std::vector<std::string>&,
                                     const std::string& message) {
                             errors.push_back({"", 0, key, message});
                           });
  return errors;
}

}  // namespace radcal::daemon
