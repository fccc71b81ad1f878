// The table of every configuration key. Each entry names its YAML path, how to reach its field,
// its range or choices, its unit and what it means; the default comes from the field's member
// initialiser (daemon_config.hpp) and is filled in once the table is built.
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <string>
#include <system_error>
#include <type_traits>
#include <utility>

#include "config_table.hpp"
#include "enum_names.hpp"
#include "radcal/serial/serial_port.hpp"
#include "suggest.hpp"

namespace radcal::daemon {
namespace detail {
namespace {

// A field of the owner, as a generic lambda that works on a const and a mutable owner alike.
#define RADCAL_FIELD(member) \
  [](auto& owner) -> auto& { \
    return owner.member;     \
  }

template <typename Owner>
class Spec {
 public:
  explicit Spec(KeyDef<Owner>* def) : def_(def) {}

  Spec& Unit(std::string unit) {
    def_->key.unit = std::move(unit);
    return *this;
  }
  Spec& Check(std::function<std::string(const Value&)> check) {
    def_->check = std::move(check);
    return *this;
  }
  Spec& Hex(int digits) {
    def_->key.hex_digits = digits;
    return *this;
  }
  Spec& Required() {
    def_->key.required = true;
    return *this;
  }
  /// The lower bound is excluded: (min, max].
  Spec& AboveMin() {
    def_->key.min_exclusive = true;
    return *this;
  }
  /// The upper bound is excluded: [min, max).
  Spec& BelowMax() {
    def_->key.max_exclusive = true;
    return *this;
  }

 private:
  KeyDef<Owner>* def_;
};

template <typename Owner>
class Builder {
 public:
  explicit Builder(std::vector<KeyDef<Owner>>* defs) : defs_(defs) {}

  template <typename Ref>
  Spec<Owner> Bool(std::string path, Ref ref, std::string description) {
    KeyDef<Owner>& def = Add(std::move(path), ConfigType::kBool, std::move(description));
    def.get = [ref](const Owner& owner) -> Value { return static_cast<bool>(ref(owner)); };
    def.set = [ref](Owner& owner, const Value& value) { ref(owner) = std::get<bool>(value); };
    return Spec<Owner>(&def);
  }

  template <typename Ref>
  Spec<Owner> Int(std::string path, Ref ref, double min, double max, std::string description) {
    KeyDef<Owner>& def = Add(std::move(path), ConfigType::kInt, std::move(description));
    SetRange(def, min, max);
    def.get = [ref](const Owner& owner) -> Value { return static_cast<std::int64_t>(ref(owner)); };
    def.set = [ref](Owner& owner, const Value& value) {
      using Field = std::remove_cvref_t<decltype(ref(owner))>;
      ref(owner) = static_cast<Field>(std::get<std::int64_t>(value));
    };
    return Spec<Owner>(&def);
  }

  template <typename Ref>
  Spec<Owner> Double(std::string path, Ref ref, double min, double max, std::string description) {
    KeyDef<Owner>& def = Add(std::move(path), ConfigType::kDouble, std::move(description));
    SetRange(def, min, max);
    def.get = [ref](const Owner& owner) -> Value { return static_cast<double>(ref(owner)); };
    def.set = [ref](Owner& owner, const Value& value) { ref(owner) = std::get<double>(value); };
    return Spec<Owner>(&def);
  }

  /// A Duration field, written in seconds.
  template <typename Ref>
  Spec<Owner> Seconds(std::string path, Ref ref, double min, double max, std::string description) {
    KeyDef<Owner>& def = Add(std::move(path), ConfigType::kDouble, std::move(description));
    SetRange(def, min, max);
    def.key.unit = "s";
    // Division rather than multiplication by 1e-9: 100 ms reads back as exactly 0.1.
    def.get = [ref](const Owner& owner) -> Value {
      return static_cast<double>(ref(owner).count()) / 1e9;
    };
    def.set = [ref](Owner& owner, const Value& value) {
      ref(owner) = Duration(std::llround(std::get<double>(value) * 1e9));
    };
    return Spec<Owner>(&def);
  }

  /// A Timestamp field, written in seconds.
  template <typename Ref>
  Spec<Owner> Stamp(std::string path, Ref ref, double min, double max, std::string description) {
    KeyDef<Owner>& def = Add(std::move(path), ConfigType::kDouble, std::move(description));
    SetRange(def, min, max);
    def.key.unit = "s";
    def.get = [ref](const Owner& owner) -> Value {
      return static_cast<double>(ref(owner).ns()) / 1e9;
    };
    def.set = [ref](Owner& owner, const Value& value) {
      ref(owner) = Timestamp(std::llround(std::get<double>(value) * 1e9));
    };
    return Spec<Owner>(&def);
  }

  /// A std::optional<double> field; null leaves it empty.
  template <typename Ref>
  Spec<Owner> OptionalDouble(std::string path, Ref ref, double min, double max,
                             std::string description) {
    KeyDef<Owner>& def = Add(std::move(path), ConfigType::kDouble, std::move(description));
    SetRange(def, min, max);
    def.key.nullable = true;
    def.get = [ref](const Owner& owner) -> Value {
      if (!ref(owner)) return std::monostate{};
      return *ref(owner);
    };
    def.set = [ref](Owner& owner, const Value& value) {
      if (std::holds_alternative<std::monostate>(value)) {
        ref(owner).reset();
      } else {
        ref(owner) = std::get<double>(value);
      }
    };
    return Spec<Owner>(&def);
  }

  /// A std::optional<std::array<double, N>> field; null leaves it empty.
  template <std::size_t N, typename Ref>
  Spec<Owner> OptionalList(std::string path, Ref ref, double min, double max,
                           std::string description) {
    KeyDef<Owner>& def = Add(std::move(path), ConfigType::kDoubleList, std::move(description));
    SetRange(def, min, max);
    def.key.list_size = N;
    def.key.nullable = true;
    def.get = [ref](const Owner& owner) -> Value {
      if (!ref(owner)) return std::monostate{};
      return std::vector<double>(ref(owner)->begin(), ref(owner)->end());
    };
    def.set = [ref](Owner& owner, const Value& value) {
      if (std::holds_alternative<std::monostate>(value)) {
        ref(owner).reset();
        return;
      }
      const auto& list = std::get<std::vector<double>>(value);
      std::array<double, N> array{};
      for (std::size_t i = 0; i < N; ++i) array[i] = list[i];
      ref(owner) = array;
    };
    return Spec<Owner>(&def);
  }

  template <typename Ref>
  Spec<Owner> String(std::string path, Ref ref, std::string description) {
    KeyDef<Owner>& def = Add(std::move(path), ConfigType::kString, std::move(description));
    def.get = [ref](const Owner& owner) -> Value { return std::string(ref(owner)); };
    def.set = [ref](Owner& owner, const Value& value) {
      ref(owner) = std::get<std::string>(value);
    };
    return Spec<Owner>(&def);
  }

  /// A string field restricted to `choices`.
  template <std::size_t N, typename Ref>
  Spec<Owner> Choice(std::string path, Ref ref, const std::array<std::string_view, N>& choices,
                     std::string description) {
    Spec<Owner> spec = String(std::move(path), ref, std::move(description));
    KeyDef<Owner>& def = defs_->back();
    def.key.type = ConfigType::kEnum;
    def.key.choices.assign(choices.begin(), choices.end());
    return spec;
  }

  /// An enum field, by the names of enum_names.hpp.
  template <typename Ref>
  Spec<Owner> Enum(std::string path, Ref ref, std::string description) {
    using EnumType = std::remove_cvref_t<decltype(ref(std::declval<Owner&>()))>;
    KeyDef<Owner>& def = Add(std::move(path), ConfigType::kEnum, std::move(description));
    const auto& names = EnumNames<EnumType>::kNames;
    def.key.choices.assign(names.begin(), names.end());
    def.get = [ref](const Owner& owner) -> Value { return std::string(NameOf(ref(owner))); };
    def.set = [ref](Owner& owner, const Value& value) {
      const std::string& name = std::get<std::string>(value);
      const auto& all = EnumNames<EnumType>::kNames;
      for (std::size_t i = 0; i < all.size(); ++i) {
        if (all[i] == name) ref(owner) = static_cast<EnumType>(i);
      }
    };
    return Spec<Owner>(&def);
  }

  /// The radar list's place among the top-level keys.
  void RadarList(std::string path, std::string description) {
    Add(std::move(path), ConfigType::kRadarList, std::move(description));
  }

 private:
  KeyDef<Owner>& Add(std::string path, ConfigType type, std::string description) {
    KeyDef<Owner>& def = defs_->emplace_back();
    def.key.path = std::move(path);
    def.key.type = type;
    def.key.description = std::move(description);
    return def;
  }

  static void SetRange(KeyDef<Owner>& def, double min, double max) {
    def.key.min = min;
    def.key.max = max;
  }

  std::vector<KeyDef<Owner>>* defs_;
};

std::string NonEmpty(const Value& value) {
  return std::get<std::string>(value).empty() ? "must not be empty" : "";
}

std::string AbsolutePath(const Value& value) {
  const std::string& path = std::get<std::string>(value);
  return path.empty() || path.front() != '/' ? "must be an absolute path, got '" + path + "'" : "";
}

std::string RadarName(const Value& value) {
  const std::string& name = std::get<std::string>(value);
  if (name.empty() || name.size() > 64) return "must have 1 to 64 characters of [a-z0-9_-]";
  for (const char c : name) {
    const bool allowed = (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
    if (!allowed) return "'" + name + "' may only contain a-z, 0-9, '_' and '-'";
  }
  return "";
}

// The limits of SocketCanOptions::IsValid: a network interface name of 1..15 characters.
std::string CanInterface(const Value& value) {
  const std::string& name = std::get<std::string>(value);
  if (name.empty() || name.size() > 15) {
    return "must have 1 to 15 characters, got '" + name + "'";
  }
  if (name.find_first_of(" \t/") != std::string::npos) {
    return "'" + name + "' contains a blank or '/'";
  }
  return "";
}

std::string BaudRate(const Value& value) {
  const std::int64_t baud = std::get<std::int64_t>(value);
  if (baud > 0 && baud <= UINT32_MAX &&
      serial::IsSupportedBaudRate(static_cast<std::uint32_t>(baud))) {
    return "";
  }
  std::string rates;
  for (const std::uint32_t rate : serial::SupportedBaudRates()) {
    rates += (rates.empty() ? "" : ", ") + std::to_string(rate);
  }
  return std::to_string(baud) + " is not a rate termios can set (" + rates + ")";
}

std::string SensorOffset(const Value& value) {
  const std::int64_t offset = std::get<std::int64_t>(value);
  return offset % 0x100 == 0 ? "" : FormatValue(value, 3) + " is not a multiple of 0x100";
}

std::string UnitQuaternion(const Value& value) {
  if (std::holds_alternative<std::monostate>(value)) return "";
  const auto& q = std::get<std::vector<double>>(value);
  double norm2 = 0.0;
  for (const double x : q) norm2 += x * x;
  const double norm = std::sqrt(norm2);
  if (std::abs(norm - 1.0) <= 1e-3) return "";
  return "norm " + FormatValue(norm) + " is not within 1e-3 of 1";
}

std::vector<KeyDef<DaemonConfig>> GlobalKeys() {
  std::vector<KeyDef<DaemonConfig>> defs;
  defs.reserve(128);
  Builder<DaemonConfig> b(&defs);

  b.String("daemon.state_dir", RADCAL_FIELD(daemon.state_dir),
           "calibration state of every radar, one subfolder per radar name")
      .Check(AbsolutePath);
  b.String("daemon.runtime_dir", RADCAL_FIELD(daemon.runtime_dir),
           "runtime directory; the control socket lives here")
      .Check(AbsolutePath);
  b.Enum("daemon.log_level", RADCAL_FIELD(daemon.log_level), "least severity that is logged");
  b.Bool("daemon.sd_notify", RADCAL_FIELD(daemon.sd_notify),
         "tell systemd READY=1, STATUS= and WATCHDOG=1 when NOTIFY_SOCKET is set (the watchdog "
         "interval is systemd's WatchdogSec)");
  b.Int("daemon.worker_nice", RADCAL_FIELD(daemon.worker_nice), -20, 19,
        "nice value of the calibration worker, so that a solve never starves the readers");

  b.Enum("camera.source", RADCAL_FIELD(camera.source),
         "where the camera egomotion comes from: poses (tum, lcm) or frames (euroc, "
         "video-file, v4l2, gstreamer) turned into poses by camera.mode");
  b.Bool("camera.metric", RADCAL_FIELD(camera.metric),
         "the egomotion is metric (fiducial, stereo, VIO, GNSS): scale fixed to 1; for lcm, "
         "false also accepts messages with metric == false");
  b.Enum("camera.mode", RADCAL_FIELD(camera.mode),
         "frame sources: monocular visual odometry (scale unknown) or metric poses from a "
         "chessboard or an AprilTag");
  b.String("camera.intrinsics", RADCAL_FIELD(camera.intrinsics),
           "OpenCV calibration YAML or Kalibr camchain; required by frame sources");
  b.String("camera.kalibr_camera", RADCAL_FIELD(camera.kalibr_camera),
           "camera of a Kalibr camchain")
      .Check(NonEmpty);
  b.String("camera.tum.file", RADCAL_FIELD(camera.tum.file),
           "TUM pose file T_wc ('# segment N' lines mark scale segments); empty: from the "
           "command line");
  b.String("camera.euroc.folder", RADCAL_FIELD(camera.euroc.folder),
           "EuRoC camera folder (data.csv, data/); empty: from the command line");
  b.String("camera.video_file.path", RADCAL_FIELD(camera.video_file.path),
           "video file; frame stamps from its presentation times; empty: from the command line");
  b.Stamp("camera.video_file.start_s", RADCAL_FIELD(camera.video_file.start), 0, 1e10,
          "stamp of the video's first frame");
  b.String("camera.v4l2.device", RADCAL_FIELD(camera.v4l2.device),
           "V4L2 device node, /dev/v4l/by-id/ symlink or index N; required by source v4l2");
  b.String("camera.gstreamer.pipeline", RADCAL_FIELD(camera.gstreamer.pipeline),
           "GStreamer pipeline ending in an appsink; required by source gstreamer");
  b.Bool("camera.gstreamer.end_is_loss", RADCAL_FIELD(camera.gstreamer.end_is_loss),
         "the end of the pipeline's stream is a lost source (reopened), not the end");
  b.Int("camera.chessboard.inner_corners_x", RADCAL_FIELD(camera.chessboard.inner_corners_x), 3,
        1000, "inner corners along the board's x (one of x and y odd, the other even)");
  b.Int("camera.chessboard.inner_corners_y", RADCAL_FIELD(camera.chessboard.inner_corners_y), 3,
        1000, "inner corners along the board's y");
  b.Double("camera.chessboard.square_size_m", RADCAL_FIELD(camera.chessboard.square_size_m), 1e-4,
           100, "edge of one square")
      .Unit("m");
  b.Choice("camera.apriltag.family", RADCAL_FIELD(camera.apriltag.family), kAprilTagFamilies,
           "AprilTag family");
  b.Int("camera.apriltag.tag_id", RADCAL_FIELD(camera.apriltag.tag_id), 0, 1'000'000,
        "id of the tag whose frame is the world");
  b.Double("camera.apriltag.tag_size_m", RADCAL_FIELD(camera.apriltag.tag_size_m), 1e-4, 100,
           "edge of the tag's black square")
      .Unit("m");
  b.String("camera.lcm.url", RADCAL_FIELD(camera.lcm.url),
           "LCM provider URL; empty: LCM's default ($LCM_DEFAULT_URL, else UDP multicast)");
  b.String("camera.lcm.channel", RADCAL_FIELD(camera.lcm.channel), "channel of radcal.pose_t")
      .Check(NonEmpty);
  b.String("camera.lcm.world_frame", RADCAL_FIELD(camera.lcm.world_frame),
           "required world_frame of the messages; empty accepts any");
  b.String("camera.lcm.body_frame", RADCAL_FIELD(camera.lcm.body_frame),
           "required body_frame of the messages; empty accepts any");

  b.RadarList("radars", "the radars, each with its own calibration state (at least one)");

  b.Seconds("window.length_s", RADCAL_FIELD(window.length), 1, 3600,
            "length of the sliding window of radar frames and camera poses");
  b.Seconds("window.knot_spacing_s", RADCAL_FIELD(window.knot_spacing), 0.01, 2,
            "knot spacing of the egomotion spline");

  b.Seconds("monitor.period_s", RADCAL_FIELD(monitor.period), 0.1, 60,
            "how often the excitation monitor judges the window");
  b.Double("monitor.min_second_axis_rate_radps", RADCAL_FIELD(monitor.min_second_axis_rate_radps),
           0, 10, "least RMS angular rate about the second rotation axis (the lever arm needs two)")
      .Unit("rad/s");
  b.Double("monitor.min_direction_spread", RADCAL_FIELD(monitor.min_direction_spread), 0, 0.5,
           "least second eigenvalue of the spread of travel directions (R_cr needs two)");
  b.Double("monitor.min_relative_speed", RADCAL_FIELD(monitor.min_relative_speed), 0, 1,
           "samples slower than this fraction of the RMS speed carry no direction");
  b.Double("monitor.min_rms_acceleration_mps2", RADCAL_FIELD(monitor.min_rms_acceleration_mps2), 0,
           100,
           "least noise-corrected RMS change of the radar velocity per second (the time offset "
           "needs a changing velocity)")
      .Unit("m/s^2");
  b.Seconds("monitor.acceleration_lag_s", RADCAL_FIELD(monitor.acceleration_lag), 0.05, 10,
            "the lag over which the radar velocity's change is measured");
  b.Double("monitor.min_rms_speed_mps", RADCAL_FIELD(monitor.min_rms_speed_mps), 0, 100,
           "least RMS radar speed (the scale, rotation and time offset need motion)")
      .Unit("m/s");
  b.Seconds("monitor.min_span_s", RADCAL_FIELD(monitor.min_span), 0, 3600,
            "least span of data in the window before a calibration");
  b.Seconds("monitor.min_moving_time_s", RADCAL_FIELD(monitor.min_moving_time), 0, 3600,
            "least time in the window during which the radar reported motion");

  b.Seconds("recalibration.cooldown_s", RADCAL_FIELD(recalibration.cooldown), 0, 86400,
            "least time between two calibrations of a radar; below window.length_s two windows "
            "share data, which fusion would count twice");
  b.Double("recalibration.time_offset_window_s", RADCAL_FIELD(recalibration.time_offset_window_s),
           1e-3, 10, "the time offset is searched in [-window, window]")
      .Unit("s");
  b.Enum("recalibration.residual", RADCAL_FIELD(recalibration.residual),
         "radar residual: one per detection (doppler) or one per frame (ego-velocity)");
  b.Bool("recalibration.static_scene_check", RADCAL_FIELD(recalibration.static_scene_check),
         "drop detections that are no static world point seen again, then solve again");
  b.Int("recalibration.max_iterations", RADCAL_FIELD(recalibration.max_iterations), 1, 1000,
        "solver iterations of the batch problem");
  b.Int("recalibration.threads", RADCAL_FIELD(recalibration.threads), 1, 64,
        "solver threads of the batch problem");

  b.Double("acceptance.max_rotation_stddev_deg", RADCAL_FIELD(acceptance.max_rotation_stddev_deg),
           0, 180, "largest rotation stddev about any camera axis of an accepted result")
      .AboveMin()
      .Unit("deg");
  b.Double("acceptance.max_translation_stddev_m", RADCAL_FIELD(acceptance.max_translation_stddev_m),
           0, 10, "largest translation stddev along any camera axis of an accepted result")
      .AboveMin()
      .Unit("m");
  b.Double("acceptance.max_time_offset_stddev_s", RADCAL_FIELD(acceptance.max_time_offset_stddev_s),
           0, 1, "largest time offset stddev of an accepted result")
      .AboveMin()
      .Unit("s");
  b.Double("acceptance.min_radar_whitened_rms", RADCAL_FIELD(acceptance.min_radar_whitened_rms), 0,
           100, "least RMS of the whitened radar residual (about 1 when the noise model fits)");
  b.Double("acceptance.max_radar_whitened_rms", RADCAL_FIELD(acceptance.max_radar_whitened_rms), 0,
           100, "largest RMS of the whitened radar residual")
      .AboveMin();

  b.Double("drift.significance", RADCAL_FIELD(drift.significance), 0, 1,
           "chi-square significance at which the fused and the active calibration differ")
      .AboveMin()
      .BelowMax();
  b.Double("drift.min_rotation_deg", RADCAL_FIELD(drift.min_rotation_deg), 0, 180,
           "rotation differences below this are never drift")
      .Unit("deg");
  b.Double("drift.min_translation_m", RADCAL_FIELD(drift.min_translation_m), 0, 10,
           "translation differences below this are never drift")
      .Unit("m");
  b.Double("drift.min_time_offset_s", RADCAL_FIELD(drift.min_time_offset_s), 0, 1,
           "time offset differences below this are never drift")
      .Unit("s");
  b.Int("drift.consecutive_windows", RADCAL_FIELD(drift.consecutive_windows), 1, 100,
        "accepted windows in a row that must show the drift (k)");
  b.Enum("drift.policy", RADCAL_FIELD(drift.policy),
         "on drift: adopt the new calibration, or hold the active one and report");

  b.Int("queues.radar_frames", RADCAL_FIELD(queues.radar_frames), 1, 1'000'000,
        "decoded radar frames queued per radar");
  b.Int("queues.camera_frames", RADCAL_FIELD(queues.camera_frames), 1, 1000,
        "camera frames queued before pose estimation (the oldest is dropped when full)");
  b.Int("queues.camera_poses", RADCAL_FIELD(queues.camera_poses), 1, 1'000'000,
        "camera poses queued for the window");
  return defs;
}

std::vector<KeyDef<RadarConfig>> RadarKeys() {
  std::vector<KeyDef<RadarConfig>> defs;
  defs.reserve(64);
  Builder<RadarConfig> b(&defs);

  b.String("name", RADCAL_FIELD(name), "unique name, [a-z0-9_-]+: the state folder, log lines")
      .Check(RadarName)
      .Required();
  b.Enum("source", RADCAL_FIELD(source),
         "TI mmWave over a serial port, TI CAN / CAN-FD on SocketCAN, or a recorded log")
      .Required();

  b.String("serial.device", RADCAL_FIELD(serial.device),
           "serial device node or udev symlink; required by source serial");
  b.Int("serial.baud_rate", RADCAL_FIELD(serial.baud_rate), 1, 4'000'000,
        "line rate (also of a replayed ti-uart / ti-chunks capture)")
      .Unit("bit/s")
      .Check(BaudRate);
  b.Bool("serial.exclusive", RADCAL_FIELD(serial.exclusive),
         "open the port exclusively (TIOCEXCL)");
  b.Enum("serial.framing", RADCAL_FIELD(serial.framing),
         "UART framing: the out-of-box demo (SDK 1.x-3.x) or the 3-D People Counting lab");
  b.Bool("serial.refine_stamps", RADCAL_FIELD(serial.refine_stamps),
         "stamp frames from the radar's timeCpuCycles counter (out-of-box framing only)");

  b.String("can.interface", RADCAL_FIELD(can.interface), "SocketCAN interface").Check(CanInterface);
  b.Enum("can.mode", RADCAL_FIELD(can.mode),
         "CAN FD (64-byte frames) or Classical CAN (also for a replayed candump log)");
  b.Int("can.sensor_offset", RADCAL_FIELD(can.sensor_offset), 0, 0x700,
        "this radar's identifier offset, 0x000..0x700 in steps of 0x100, one per radar on a bus")
      .Hex(3)
      .Check(SensorOffset);

  b.String("replay.file", RADCAL_FIELD(replay.file),
           "recorded radar log; empty: from the command line");
  b.Enum("replay.format", RADCAL_FIELD(replay.format), "format of the log; auto: from its bytes");
  b.String("replay.topic", RADCAL_FIELD(replay.topic),
           "rosbag: the PointCloud2 topic; empty: the bag's only one");
  b.Enum("replay.pace", RADCAL_FIELD(replay.pace),
         "deliver each frame when its stamp is due, or as fast as the daemon takes them");
  b.Double("replay.speed", RADCAL_FIELD(replay.speed), 0, 1000,
           "playback speed of the recorded pace, 2 = twice as fast")
      .AboveMin();

  b.Double("ego_velocity.min_range_m", RADCAL_FIELD(ego_velocity.min_range_m), 0, 1e5,
           "detections nearer than this are dropped")
      .Unit("m");
  b.Double("ego_velocity.max_range_m", RADCAL_FIELD(ego_velocity.max_range_m), 0, 1e5,
           "detections farther than this are dropped")
      .AboveMin()
      .Unit("m");
  b.Double("ego_velocity.min_snr_db", RADCAL_FIELD(ego_velocity.min_snr_db), -100, 200,
           "detections below this SNR are dropped")
      .Unit("dB");
  b.Enum("ego_velocity.model", RADCAL_FIELD(ego_velocity.model),
         "3-D or planar velocity; auto: planar when every z is 0");
  b.Enum("ego_velocity.fit", RADCAL_FIELD(ego_velocity.fit),
         "least squares or orthogonal distance regression on the inliers");
  b.OptionalDouble("ego_velocity.doppler_sigma_mps", RADCAL_FIELD(ego_velocity.doppler_sigma_mps),
                   1e-4, 10, "Doppler noise of one detection; null: measured in every window")
      .Unit("m/s");
  b.Double("ego_velocity.doppler_ambiguity_mps", RADCAL_FIELD(ego_velocity.doppler_ambiguity_mps),
           0, 1000, "the radar profile's unambiguous velocity v_max; 0: no unwrapping")
      .Unit("m/s");
  b.Int("ego_velocity.min_inliers", RADCAL_FIELD(ego_velocity.min_inliers), 4, 100000,
        "least inliers of a usable frame");
  b.Double("ego_velocity.min_inlier_ratio", RADCAL_FIELD(ego_velocity.min_inlier_ratio), 0, 1,
           "least inliers / gated detections of a usable frame");

  b.String("initial.file", RADCAL_FIELD(initial.file),
           "factory / initial calibration: JSON with a T_cam_radar object (result.json, CAD)");
  b.OptionalList<4>("initial.quaternion_wxyz", RADCAL_FIELD(initial.quaternion_wxyz), -1.001, 1.001,
                    "inline R_cr instead of the file, [w, x, y, z]; null: not given")
      .Check(UnitQuaternion);
  b.OptionalList<3>("initial.translation_m", RADCAL_FIELD(initial.translation_m), -100, 100,
                    "inline t_cr (the radar origin in the camera frame); null: not given")
      .Unit("m");
  b.OptionalDouble("initial.time_offset_s", RADCAL_FIELD(initial.time_offset_s), -10, 10,
                   "inline time offset tau; null: not given")
      .Unit("s");
  b.OptionalDouble("initial.prior_sigma.rotation_deg",
                   RADCAL_FIELD(initial.prior_rotation_sigma_deg), 0, 180,
                   "use the initial calibration as a prior with this rotation sigma; null: the "
                   "file's prior_sigma, if any")
      .AboveMin()
      .Unit("deg");
  b.OptionalDouble("initial.prior_sigma.translation_m",
                   RADCAL_FIELD(initial.prior_translation_sigma_m), 0, 100,
                   "use the initial calibration as a prior with this translation sigma; null: "
                   "the file's prior_sigma, if any")
      .AboveMin()
      .Unit("m");
  return defs;
}

#undef RADCAL_FIELD

// The shortest text that reads back as `value`, in fixed notation unless that is long (1e-09,
// 2.5e+12): 100000 and 0.0001 read better than 1e+05 and 1e-04.
std::string FormatDouble(double value) {
  char buffer[400];
  const auto [fixed_end, fixed_ec] =
      std::to_chars(buffer, buffer + sizeof buffer, value, std::chars_format::fixed);
  if (fixed_ec == std::errc() && fixed_end - buffer <= 12) return std::string(buffer, fixed_end);
  const auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, value);
  return ec == std::errc() ? std::string(buffer, end) : "?";
}

// A string that YAML reads back as the same string without quotes.
bool IsPlainSafe(const std::string& text) {
  if (text.empty()) return false;
  for (const char c : text) {
    const bool safe = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                      c == '_' || c == '-' || c == '.' || c == '/' || c == '$';
    if (!safe) return false;
  }
  if (text.front() == '-' || text.front() == '.') return false;
  // Words that YAML reads as something other than a string, and anything that starts like a
  // number.
  static const char* const kReserved[] = {"null",  "Null",  "NULL", "true", "True", "TRUE", "false",
                                          "False", "FALSE", "yes",  "no",   "on",   "off",  "Yes",
                                          "No",    "On",    "Off",  "YES",  "NO",   "ON",   "OFF"};
  for (const char* word : kReserved) {
    if (text == word) return false;
  }
  return !(text.front() >= '0' && text.front() <= '9');
}

std::string Quote(const std::string& text) {
  std::string quoted = "\"";
  for (const char c : text) {
    if (c == '"' || c == '\\') quoted += '\\';
    quoted += c;
  }
  return quoted + "\"";
}

Table BuildTable() {
  Table table;
  table.global = GlobalKeys();
  table.radar = RadarKeys();
  const DaemonConfig defaults;
  const RadarConfig radar_defaults;
  for (auto& def : table.global) {
    if (def.key.type == ConfigType::kRadarList) continue;
    def.key.default_yaml = FormatValue(def.get(defaults), def.key.hex_digits);
  }
  for (auto& def : table.radar) {
    def.key.default_yaml = FormatValue(def.get(radar_defaults), def.key.hex_digits);
  }
  for (const auto& def : table.global) {
    table.keys.push_back(def.key);
    if (def.key.type != ConfigType::kRadarList) continue;
    table.keys.back().default_yaml = "[one radar: the radars[] defaults]";
    for (const auto& radar_def : table.radar) {
      table.keys.push_back(radar_def.key);
      table.keys.back().path = "radars[]." + radar_def.key.path;
    }
  }
  return table;
}

}  // namespace

const Table& GetTable() {
  static const Table table = BuildTable();
  return table;
}

std::string FormatValue(const Value& value, int hex_digits) {
  if (std::holds_alternative<std::monostate>(value)) return "null";
  if (const bool* flag = std::get_if<bool>(&value)) return *flag ? "true" : "false";
  if (const std::int64_t* number = std::get_if<std::int64_t>(&value)) {
    if (hex_digits <= 0 || *number < 0) return std::to_string(*number);
    char buffer[32];
    const auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, *number, 16);
    std::string digits = ec == std::errc() ? std::string(buffer, end) : "?";
    if (static_cast<int>(digits.size()) < hex_digits) {
      digits.insert(0, static_cast<std::size_t>(hex_digits) - digits.size(), '0');
    }
    for (char& c : digits) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    return "0x" + digits;
  }
  if (const double* number = std::get_if<double>(&value)) return FormatDouble(*number);
  if (const std::string* text = std::get_if<std::string>(&value)) {
    return IsPlainSafe(*text) ? *text : Quote(*text);
  }
  std::string list = "[";
  for (const double element : std::get<std::vector<double>>(value)) {
    list += (list.size() > 1 ? ", " : "") + FormatDouble(element);
  }
  return list + "]";
}

namespace {

std::string CheckRange(const ConfigKey& key, double number, const std::string& text) {
  if (!key.min || !key.max) return "";
  const bool low = key.min_exclusive ? !(number > *key.min) : !(number >= *key.min);
  const bool high = key.max_exclusive ? !(number < *key.max) : !(number <= *key.max);
  if (!low && !high) return "";
  return text + " is out of range " + key.RangeText() + (key.unit.empty() ? "" : " " + key.unit);
}

}  // namespace

template <typename Owner>
std::string CheckValue(const KeyDef<Owner>& def, const Value& value) {
  const ConfigKey& key = def.key;
  std::string problem;
  if (const std::int64_t* number = std::get_if<std::int64_t>(&value)) {
    problem = CheckRange(key, static_cast<double>(*number), FormatValue(value, key.hex_digits));
  } else if (const double* real = std::get_if<double>(&value)) {
    problem = std::isfinite(*real) ? CheckRange(key, *real, FormatValue(value))
                                   : FormatValue(value) + " is not a finite number";
  } else if (const auto* list = std::get_if<std::vector<double>>(&value)) {
    if (list->size() != key.list_size) {
      problem = "expected " + std::to_string(key.list_size) + " numbers, found " +
                std::to_string(list->size());
    }
    for (std::size_t i = 0; problem.empty() && i < list->size(); ++i) {
      problem = CheckRange(key, (*list)[i],
                           "element " + std::to_string(i) + " (" + FormatDouble((*list)[i]) + ")");
    }
  } else if (const std::string* text = std::get_if<std::string>(&value);
             text != nullptr && key.type == ConfigType::kEnum) {
    bool known = false;
    for (const std::string& choice : key.choices) known = known || choice == *text;
    if (!known) {
      std::string choices;
      for (const std::string& choice : key.choices)
        choices += (choices.empty() ? "" : ", ") + choice;
      problem = "'" + *text + "' is not one of " + choices;
      if (const auto close = Closest(*text, key.choices)) {
        problem += " (did you mean '" + *close + "'?)";
      }
    }
  } else if (std::holds_alternative<std::monostate>(value) && !key.nullable) {
    problem = "must not be null";
  }
  if (problem.empty() && def.check) problem = def.check(value);
  return problem;
}

template std::string CheckValue(const KeyDef<DaemonConfig>&, const Value&);
template std::string CheckValue(const KeyDef<RadarConfig>&, const Value&);

}  // namespace detail

const char* ToString(ConfigType type) {
  switch (type) {
    case ConfigType::kBool:
      return "bool";
    case ConfigType::kInt:
      return "int";
    case ConfigType::kDouble:
      return "double";
    case ConfigType::kString:
      return "string";
    case ConfigType::kEnum:
      return "enum";
    case ConfigType::kDoubleList:
      return "list of numbers";
    case ConfigType::kRadarList:
      return "list of radar sections";
  }
  return "?";
}

std::string ConfigKey::RangeText() const {
  if (!min || !max) return "";
  const auto bound = [this](double value) {
    return hex_digits > 0 ? detail::FormatValue(static_cast<std::int64_t>(value), hex_digits)
                          : detail::FormatValue(value);
  };
  return std::string(min_exclusive ? "(" : "[") + bound(*min) + ", " + bound(*max) +
         (max_exclusive ? ")" : "]");
}

const std::vector<ConfigKey>& DaemonConfigSchema() {
  return detail::GetTable().keys;
}

}  // namespace radcal::daemon
