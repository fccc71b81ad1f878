// DaemonConfig: everything radcald reads from its YAML configuration, as plain values.
//
// radcald reads one or more radars and one camera-pose source, keeps a sliding window of both,
// watches the motion's excitation, recalibrates each radar on a snapshot of the window, gates
// and fuses the accepted results and watches them for drift. This struct is what the
// configuration says about all of that, one section per concern:
//   daemon         directories, logging, systemd notification, the worker's priority;
//   camera         where the camera egomotion comes from (frames through visual odometry or a
//                  fiducial, or ready poses from a TUM file or LCM) and whether it is metric;
//   radars[]       one entry per radar: its unique name, its source (serial, CAN, replay), its
//                  ego-velocity gates and its factory / initial calibration;
//   window         the sliding window and its egomotion spline;
//   monitor        the excitation monitor that decides when a window can show the extrinsic;
//   recalibration  when and how calib::Calibrate runs on a snapshot;
//   acceptance     the stddev and residual gates a result must pass;
//   drift          when fused results say that the mounting moved, and what to do then;
//   queues         capacities of the bounded queues between the threads.
// Field names follow the options structs of lib/ and drivers/ that they feed (EgoVelocityOptions,
// SerialPortOptions, TiCanOptions, RadarLogOptions, VideoCaptureGrabberOptions, ...), so that
// mapping them is one assignment per field; the enums below are this file's own, so that this
// header includes no driver. Every key of the YAML file, with its type, range, unit and
// description, is declared once in the schema (config_schema.hpp); the defaults are the member
// initialisers here, and a default-constructed DaemonConfig is the configuration radcald runs with
// when no file is given: one replayed radar and camera poses from a TUM file, both of whose paths
// the command line supplies.
#pragma once

#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "radcal/core/time.hpp"

namespace radcal::daemon {

// --- daemon ---------------------------------------------------------------------------------

/// spdlog's levels, by spdlog's names.
enum class LogLevel { kTrace, kDebug, kInfo, kWarn, kError, kCritical, kOff };

struct DaemonSection {
  /// Calibration state of every radar, one subfolder per radar name.
  std::string state_dir = "/var/lib/radcald";
  /// The control socket lives here.
  std::string runtime_dir = "/run/radcald";
  LogLevel log_level = LogLevel::kInfo;
  /// READY=1 / STATUS= / WATCHDOG=1 to systemd when NOTIFY_SOCKET is set; the watchdog interval
  /// is systemd's (WatchdogSec, passed as WATCHDOG_USEC).
  bool sd_notify = true;
  /// Nice value of the calibration worker thread, so that a solve never starves the readers.
  int worker_nice = 10;

  bool operator==(const DaemonSection&) const = default;
};

// --- camera ---------------------------------------------------------------------------------

/// Frame sources (euroc, video-file, v4l2, gstreamer) go through `CameraSection::mode`; pose
/// sources (tum, lcm) deliver T_wc directly.
enum class CameraSource { kTum, kEuroc, kVideoFile, kV4l2, kGStreamer, kLcm };

/// How frames become poses, as `radcal camera-poses --mode`.
enum class CameraPoseMode { kVo, kChessboard, kAprilTag };

/// True for the sources whose frames need `mode` and intrinsics.
bool IsFrameSource(CameraSource source);

struct TumInput {
  /// TUM pose file (`# segment N` lines mark scale segments).
  std::string file;

  bool operator==(const TumInput&) const = default;
};

struct EurocInput {
  /// EuRoC camera folder: data.csv and data/.
  std::string folder;

  bool operator==(const EurocInput&) const = default;
};

struct VideoFileInput {
  std::string path;
  /// Stamp of the first frame (VideoCaptureGrabberOptions::file_start).
  Timestamp start;

  bool operator==(const VideoFileInput&) const = default;
};

struct V4l2Input {
  /// Device node, /dev/v4l/by-id/ symlink or index N (/dev/videoN).
  std::string device;

  bool operator==(const V4l2Input&) const = default;
};

struct GStreamerInput {
  /// A pipeline ending in an appsink.
  std::string pipeline;
  /// VideoCaptureGrabberOptions::pipeline_end_is_loss.
  bool end_is_loss = true;

  bool operator==(const GStreamerInput&) const = default;
};

struct ChessboardTarget {
  int inner_corners_x = 9;
  int inner_corners_y = 6;
  double square_size_m = 0.1;

  bool operator==(const ChessboardTarget&) const = default;
};

struct AprilTagTarget {
  std::string family = "tag36h11";
  int tag_id = 0;
  double tag_size_m = 0.16;

  bool operator==(const AprilTagTarget&) const = default;
};

struct LcmInput {
  /// LCM provider URL; empty: LCM's default ($LCM_DEFAULT_URL, else udpm multicast).
  std::string url;
  std::string channel = "RADCAL_CAMERA_POSE";
  /// Required frame names of the messages; empty accepts any.
  std::string world_frame;
  std::string body_frame;

  bool operator==(const LcmInput&) const = default;
};

struct CameraSection {
  CameraSource source = CameraSource::kTum;
  /// The egomotion is metric (fiducial, stereo, VIO, GNSS): the scale is fixed to 1. For LCM it
  /// also decides whether messages with metric == false are refused (true) or accepted with
  /// their scale estimated per segment (false).
  bool metric = false;
  CameraPoseMode mode = CameraPoseMode::kVo;
  /// OpenCV calibration YAML or Kalibr camchain; needed by every frame source.
  std::string intrinsics;
  std::string kalibr_camera = "cam0";
  TumInput tum;
  EurocInput euroc;
  VideoFileInput video_file;
  V4l2Input v4l2;
  GStreamerInput gstreamer;
  ChessboardTarget chessboard;
  AprilTagTarget apriltag;
  LcmInput lcm;

  bool operator==(const CameraSection&) const = default;
};

// --- radars ---------------------------------------------------------------------------------

enum class RadarSource { kSerial, kCan, kReplay };

/// ti_mmwave::UartFraming.
enum class SerialFraming { kOutOfBoxDemo, kPeopleCounting };

/// can::TiCanMode.
enum class CanMode { kFd, kClassic };

/// replay::RadarLogFormat.
enum class ReplayFormat { kAuto, kCsv, kTiUart, kTiChunks, kCandump, kRosbag };

/// replay::ReplayPace.
enum class ReplayPace { kRecorded, kAsFastAsPossible };

/// radar::EgoVelocityModel and radar::EgoVelocityFit.
enum class EgoVelocityModel { kAuto, kSpatial, kPlanar };
enum class EgoVelocityFit { kLeastSquares, kOrthogonalDistance };

struct SerialInput {
  /// Device node or udev symlink (SerialByteSourceOptions::device_path).
  std::string device;
  /// Also the line rate that places frames in a replayed ti-uart / ti-chunks capture.
  std::uint32_t baud_rate = 921600;
  bool exclusive = true;
  SerialFraming framing = SerialFraming::kOutOfBoxDemo;
  /// UartDecoderOptions::refine_stamps (out-of-box framing only).
  bool refine_stamps = false;

  bool operator==(const SerialInput&) const = default;
};

struct CanInput {
  std::string interface = "can0";
  /// Also the scheme of a replayed candump log.
  CanMode mode = CanMode::kFd;
  /// TiCanOptions::sensor_offset: 0x000..0x700 in steps of 0x100, one per radar on a bus.
  std::uint32_t sensor_offset = 0x000;

  bool operator==(const CanInput&) const = default;
};

struct ReplayInput {
  std::string file;
  ReplayFormat format = ReplayFormat::kAuto;
  /// rosbag: the PointCloud2 topic; empty picks the bag's only one.
  std::string topic;
  ReplayPace pace = ReplayPace::kRecorded;
  double speed = 1.0;

  bool operator==(const ReplayInput&) const = default;
};

/// The radar::EgoVelocityOptions a daemon user tunes; the rest keep the library's defaults.
struct RadarEgoVelocity {
  double min_range_m = 0.3;
  double max_range_m = 1000.0;
  double min_snr_db = 0.0;
  EgoVelocityModel model = EgoVelocityModel::kAuto;
  EgoVelocityFit fit = EgoVelocityFit::kLeastSquares;
  /// Doppler noise of this radar [m/s]; nullopt: measured from each window (stage 0 of
  /// calib::Calibrate, CalibrationOptions::estimate_doppler_noise).
  std::optional<double> doppler_sigma_mps;
  /// v_max of the radar's profile [m/s]; 0 trusts every Doppler as reported.
  double doppler_ambiguity_mps = 0.0;
  std::size_t min_inliers = 15;
  double min_inlier_ratio = 0.5;

  bool operator==(const RadarEgoVelocity&) const = default;
};

/// The factory / initial calibration of one radar: a file with a T_cam_radar object (as
/// `radcal calibrate --prior` reads), or the same values inline. Only stored here: the file is
/// read by the daemon when it starts.
struct InitialCalibration {
  std::string file;
  /// Inline R_cr as [w, x, y, z] (norm within 1e-3 of 1) and t_cr [m]; both or neither.
  std::optional<std::array<double, 4>> quaternion_wxyz;
  std::optional<std::array<double, 3>> translation_m;
  /// Inline tau [s]; only with the inline extrinsic.
  std::optional<double> time_offset_s;
  /// The initial calibration as a Gaussian prior (thesis eq. 5.59) with these sigmas; nullopt:
  /// the file's "prior_sigma" where it has one.
  std::optional<double> prior_rotation_sigma_deg;
  std::optional<double> prior_translation_sigma_m;

  /// A file or the inline extrinsic is given.
  bool IsGiven() const { return !file.empty() || quaternion_wxyz || translation_m; }

  bool operator==(const InitialCalibration&) const = default;
};

struct RadarConfig {
  /// Unique, [a-z0-9_-]+: names the radar's state folder, log lines and control replies.
  std::string name = "radar0";
  RadarSource source = RadarSource::kReplay;
  SerialInput serial;
  CanInput can;
  ReplayInput replay;
  RadarEgoVelocity ego_velocity;
  InitialCalibration initial;

  bool operator==(const RadarConfig&) const = default;
};

// --- estimation -----------------------------------------------------------------------------

struct WindowSection {
  /// Length of the sliding window of radar frames and camera poses.
  Duration length = std::chrono::seconds(60);
  /// Knot spacing of the egomotion spline (BatchCalibrationOptions::knot_spacing).
  Duration knot_spacing = std::chrono::milliseconds(100);

  bool operator==(const WindowSection&) const = default;
};

/// online::ExcitationMonitorOptions (its `motion` are calib::MotionExcitationOptions), evaluated
/// every `period`.
struct MonitorSection {
  Duration period = std::chrono::seconds(1);
  double min_second_axis_rate_radps = 0.05;
  double min_direction_spread = 0.01;
  double min_relative_speed = 0.2;
  double min_rms_acceleration_mps2 = 0.2;
  Duration acceleration_lag = std::chrono::milliseconds(500);
  double min_rms_speed_mps = 0.25;
  Duration min_span = std::chrono::seconds(20);
  Duration min_moving_time = std::chrono::seconds(10);

  bool operator==(const MonitorSection&) const = default;
};

/// calib::RadarResidualKind.
enum class RadarResidual { kDoppler, kEgoVelocity };

struct RecalibrationSection {
  /// Least time from one calibration's snapshot to the next. At window.length no two accepted
  /// windows share data, which fusion and the drift test assume.
  Duration cooldown = std::chrono::seconds(60);
  double time_offset_window_s = 0.25;
  RadarResidual residual = RadarResidual::kDoppler;
  /// CalibrationOptions::static_scene.enabled.
  bool static_scene_check = true;
  int max_iterations = 50;
  int threads = 1;

  bool operator==(const RecalibrationSection&) const = default;
};

struct AcceptanceSection {
  /// Largest stddev of a result to accept, per rotation axis [deg], per translation axis [m],
  /// and of the time offset [s].
  double max_rotation_stddev_deg = 0.5;
  double max_translation_stddev_m = 0.02;
  double max_time_offset_stddev_s = 0.002;
  /// Plausible range of CalibrationResult::radar_whitened_rms (about 1 when the noise model
  /// fits).
  double min_radar_whitened_rms = 0.5;
  double max_radar_whitened_rms = 2.0;

  bool operator==(const AcceptanceSection&) const = default;
};

enum class DriftPolicy { kAdopt, kHold };

struct DriftSection {
  /// Chi-square significance of the difference between the fused and the active calibration.
  double significance = 0.999;
  /// Differences below these floors are never drift.
  double min_rotation_deg = 0.5;
  double min_translation_m = 0.02;
  double min_time_offset_s = 0.005;
  /// Drift is declared after this many consecutive accepted windows show it.
  int consecutive_windows = 2;
  /// kAdopt: the drifted calibration becomes active; kHold: the active one stays and drift is
  /// reported.
  DriftPolicy policy = DriftPolicy::kAdopt;

  bool operator==(const DriftSection&) const = default;
};

struct QueueSection {
  /// Decoded radar frames per radar, camera frames before pose estimation, camera poses.
  std::size_t radar_frames = 256;
  std::size_t camera_frames = 4;
  std::size_t camera_poses = 256;

  bool operator==(const QueueSection&) const = default;
};

struct DaemonConfig {
  DaemonSection daemon;
  CameraSection camera;
  std::vector<RadarConfig> radars = {RadarConfig{}};
  WindowSection window;
  MonitorSection monitor;
  RecalibrationSection recalibration;
  AcceptanceSection acceptance;
  DriftSection drift;
  QueueSection queues;

  /// False with every problem, one "key.path: message" per line, in *error (if not null). The
  /// same checks as ValidateDaemonConfig (config_loader.hpp) without the recorded inputs.
  bool IsValid(std::string* error) const;

  bool operator==(const DaemonConfig&) const = default;
};

/// Whether a configuration's inputs are recordings: every radar a replay and the camera a TUM
/// file, an EuRoC folder or a video file (kAll: radcald runs it as a replay, on the recordings'
/// own time base), none of them (kNone: live), or some (kMixed: refused, the time bases differ).
enum class RecordedInputs { kNone, kAll, kMixed };
RecordedInputs RecordedInputsOf(const DaemonConfig& config);

/// One "key.path = value" line per key, in schema order, each value that differs from
/// the default followed by "(default: ...)". For the daemon's start-up log.
std::string Describe(const DaemonConfig& config);

/// The YAML names of the enums ("info", "video-file", "people-counting", ...).
const char* ToString(LogLevel level);
const char* ToString(CameraSource source);
const char* ToString(CameraPoseMode mode);
const char* ToString(RadarSource source);
const char* ToString(SerialFraming framing);
const char* ToString(CanMode mode);
const char* ToString(ReplayFormat format);
const char* ToString(ReplayPace pace);
const char* ToString(EgoVelocityModel model);
const char* ToString(EgoVelocityFit fit);
const char* ToString(RadarResidual residual);
const char* ToString(DriftPolicy policy);

}  // namespace radcal::daemon
