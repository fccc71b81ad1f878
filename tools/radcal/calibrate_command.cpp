// `radcal calibrate`: the offline spatiotemporal calibration of a recorded radar log against
// camera poses, with no initial guess. Writes result.json (schema in docs/formats.md) and prints a
// summary; the exit code says whether the answer can be used.
//
// The file at --out always belongs to the last run, so that a script never reads an earlier
// run's answer after a failure: a calibration (exit 0, 3, 4) and a run that could not read its
// inputs (exit 1) write result.json, the latter with status "failed" and the reason as message; a
// usage error (exit 2) and a result that could not be written remove a result.json left there.
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "command_line.hpp"
#include "commands.hpp"
#include "radar_log_options.hpp"
#include "radcal/calib/calibration_json.hpp"
#include "radcal/calib/calibration_pipeline.hpp"
#include "radcal/geometry/quaternion.hpp"
#include "radcal/geometry/so3.hpp"
#include "radcal/io/atomic_file.hpp"
#include "radcal/io/tum_poses.hpp"
#include "radcal/replay/radar_log.hpp"
#include "radcal/rosbag/bag.hpp"
#include "radcal/rosbag/pose_message.hpp"

namespace radcal::cli {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;
constexpr double kDegToRad = std::numbers::pi / 180.0;

// Progress lines on stderr, stamped with the seconds since the command started.
class Progress {
 public:
  explicit Progress(bool enabled) : enabled_(enabled) {}
  void operator()(std::string_view line) const {
    if (!enabled_) return;
    const double elapsed_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    std::fprintf(stderr, "[%6.2f s] %.*s\n", elapsed_s, static_cast<int>(line.size()), line.data());
  }

 private:
  bool enabled_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

Result<std::vector<StampedPose>> ReadCameraPoses(const std::string& path, const std::string& format,
                                                 const std::string& topic) {
  if (format == "tum") return io::ReadTumPoses(path);
  Result<rosbag::Bag> bag = rosbag::Bag::Open(path);
  if (!bag.ok()) return bag.error();
  if (topic.empty()) {
    std::string topics;
    for (const std::string& name : bag->Topics()) topics += (topics.empty() ? "" : ", ") + name;
    return Error{ErrorCode::kInvalidArgument,
                 "--camera-topic is required for a rosbag (topics: " + topics + ")"};
  }
  return rosbag::ReadPoses(*bag, topic);
}

// Keeps the elements whose stamp lies in [begin, end] and is after the previous kept one: a
// recording whose clock steps back would otherwise break the spline's time axis. Returns how many
// were dropped for going backwards.
template <typename T>
std::size_t KeepOrderedWithin(std::vector<T>* items, Timestamp begin, Timestamp end) {
  std::vector<T> kept;
  kept.reserve(items->size());
  std::size_t backwards = 0;
  for (T& item : *items) {
    if (item.stamp < begin || end < item.stamp) continue;
    if (!kept.empty() && !(kept.back().stamp < item.stamp)) {
      ++backwards;
      continue;
    }
    kept.push_back(std::move(item));
  }
  *items = std::move(kept);
  return backwards;
}

Result<calib::ExtrinsicPrior> PriorFrom(const std::string& path) {
  Result<calib::ExtrinsicFile> file = calib::ReadExtrinsicFile(path);
  if (!file.ok()) return file.error();
  calib::ExtrinsicPrior prior;
  prior.T_cr = file->T_cr;
  if (file->prior_translation_sigma_m) prior.translation_sigma_m = *file->prior_translation_sigma_m;
  if (file->prior_rotation_sigma_deg) {
    prior.rotation_sigma_rad = *file->prior_rotation_sigma_deg * kDegToRad;
  }
  return prior;
}

void PrintAnswer(const calib::CalibrationResult& r, bool metric) {
  const calib::CalibrationParameters& p = r.parameters;
  const Eigen::Vector4d q = p.QuaternionWxyz();
  const Eigen::Vector3d rotvec_deg = kRadToDeg * geometry::LogSO3<double>(p.T_cr.R);
  const Eigen::VectorXd& s = r.stddev;
  std::printf("  T_cam_radar q_wxyz      [%.6f, %.6f, %.6f, %.6f]\n", q[0], q[1], q[2], q[3]);
  std::printf("  rotation vector         [%.3f, %.3f, %.3f] deg   +- [%.3f, %.3f, %.3f] deg\n",
              rotvec_deg.x(), rotvec_deg.y(), rotvec_deg.z(), kRadToDeg * s[0], kRadToDeg * s[1],
              kRadToDeg * s[2]);
  std::printf("  translation             [%.4f, %.4f, %.4f] m     +- [%.4f, %.4f, %.4f] m\n",
              p.T_cr.t.x(), p.T_cr.t.y(), p.T_cr.t.z(), s[3], s[4], s[5]);
  std::printf("  time offset             %.3f ms +- %.3f ms\n", 1e3 * p.time_offset_s, 1e3 * s[6]);
  if (metric) {
    std::printf("  scale                   1 (metric camera poses)\n");
  } else {
    std::printf("  scale                   %.5f +- %.5f\n", p.scale, s[7]);
  }
}

void PrintComparison(const calib::CalibrationParameters& p, const calib::ExtrinsicFile& reference) {
  const double rotation_error_deg =
      kRadToDeg * geometry::LogSO3<double>(p.T_cr.R * reference.T_cr.R.transpose()).norm();
  const Eigen::Vector3d dt = p.T_cr.t - reference.T_cr.t;
  const Eigen::Vector4d q =
      geometry::ToWxyz<double>(geometry::QuaternionFromRotationMatrix<double>(reference.T_cr.R));
  std::printf("reference\n");
  std::printf("  T_cam_radar q_wxyz      [%.6f, %.6f, %.6f, %.6f]\n", q[0], q[1], q[2], q[3]);
  std::printf("  translation             [%.4f, %.4f, %.4f] m\n", reference.T_cr.t.x(),
              reference.T_cr.t.y(), reference.T_cr.t.z());
  if (reference.time_offset_s) {
    std::printf("  time offset             %.3f ms\n", 1e3 * *reference.time_offset_s);
  }
  if (reference.scale) std::printf("  scale                   %.5f\n", *reference.scale);
  std::printf("difference (estimate - reference)\n");
  std::printf("  rotation                %.3f deg\n", rotation_error_deg);
  std::printf("  translation             %.2f cm  [%.2f, %.2f, %.2f] cm\n", 100.0 * dt.norm(),
              100.0 * dt.x(), 100.0 * dt.y(), 100.0 * dt.z());
  if (reference.time_offset_s) {
    std::printf("  time offset             %.3f ms\n",
                1e3 * (p.time_offset_s - *reference.time_offset_s));
  }
  if (reference.scale) {
    std::printf("  scale                   %.3f %%\n", 100.0 * (p.scale / *reference.scale - 1.0));
  }
}

// Removes what an earlier run left at `out`: only a regular file, never a folder named by mistake.
void RemoveStaleResult(const std::optional<std::string>& out) {
  if (!out) return;
  std::error_code error;
  if (std::filesystem::symlink_status(*out, error).type() != std::filesystem::file_type::regular) {
    return;
  }
  if (!std::filesystem::remove(*out, error) && error) {
    std::fprintf(stderr, "radcal calibrate: cannot remove the earlier %s: %s\n", out->c_str(),
                 error.message().c_str());
  }
}

// Writes result.json; when that fails, no earlier result may stand in for this run's.
bool WriteResult(const std::string& out, const calib::CalibrationReport& report,
                 const calib::CalibrationOptions& options, const calib::CalibrationInputs& inputs) {
  const std::string json = calib::CalibrationResultJson(report, options, inputs).dump(2) + "\n";
  if (Status written = io::WriteFileAtomically(out, json); !written.ok()) {
    std::fprintf(stderr, "radcal calibrate: %s\n", written.error().ToString().c_str());
    RemoveStaleResult(out);
    return false;
  }
  return true;
}

// A run that could not read what it was given: the reason on stderr and as the message of a
// failed result.json (no numbers, no counts: nothing was calibrated).
int InputFailure(const std::string& reason, const std::string& out,
                 const calib::CalibrationOptions& options, const calib::CalibrationInputs& inputs) {
  std::fprintf(stderr, "radcal calibrate: %s\n", reason.c_str());
  calib::CalibrationReport report;
  report.result.status = calib::CalibrationStatus::kFailed;
  report.result.message = reason;
  WriteResult(out, report, options, inputs);
  return kExitFailure;
}

// A usage error: the command line asked for nothing that can run.
int UsageFailureWithoutResult(const Error& error, const std::optional<std::string>& out) {
  RemoveStaleResult(out);
  return UsageFailure(error);
}

int ExitCodeOf(calib::CalibrationStatus status) {
  switch (status) {
    case calib::CalibrationStatus::kOk:
      return kExitOk;
    case calib::CalibrationStatus::kDegenerate:
      return kExitDegenerate;
    case calib::CalibrationStatus::kFailed:
      return kExitCalibrationFailed;
  }
  return kExitCalibrationFailed;
}

}  // namespace

int RunCalibrate(const Arguments& args) {
  std::vector<OptionSpec> specs = {
      {"--radar", "FILE", "recorded radar log (required)"},
      {"--camera-poses", "FILE", "camera poses T_world_camera (required)"},
      {"--camera-format", "FORMAT", "tum | rosbag (default: rosbag for *.bag, else tum)"},
      {"--camera-topic", "T", "rosbag: geometry_msgs/PoseStamped or nav_msgs/Odometry topic"},
      {"--out", "JSON",
       "result file to write (required); on exit 1 it says failed and why, on exit 2 an "
       "earlier one is removed"},
      {"--metric", "", "the camera poses are metric (fiducial, stereo, GNSS): scale fixed to 1"},
      {"--time-offset-window", "S", "search the time offset in [-S, S] (default 0.25)"},
      {"--knot-spacing", "S", "B-spline knot spacing (default 0.1)"},
      {"--residual", "KIND", "doppler | ego-velocity: the radar residual (default doppler)"},
      {"--doppler-sigma", "MPS",
       "the radar's Doppler noise [m/s]; default: measured from the recording"},
      {"--prior", "FILE",
       "extrinsic prior (T_cam_radar JSON, e.g. a result.json or a CAD value; optional "
       "prior_sigma {rotation_deg, translation_m}, default 30 deg, 0.1 m)"},
      {"--initial-guess", "FILE",
       "start from this extrinsic (T_cam_radar JSON) instead of the "
       "closed form"},
      {"--reference", "FILE", "print the difference to this extrinsic (T_cam_radar JSON)"},
      {"--from", "S", "use data from S seconds after the first camera pose (default 0)"},
      {"--to", "S", "use data up to S seconds after the first camera pose (default: all)"},
      {"--no-static-scene-check", "",
       "keep the detections that are no static world point seen again (by default they are "
       "dropped and the batch solved again: multipath ghosts bias the scale)"},
      {"--quiet", "", "no progress lines on stderr"},
  };
  AppendRadarLogOptionSpecs("--radar-format", "--radar-topic", &specs);
  CommandLine command_line(
      "calibrate",
      "Estimates the radar-to-camera extrinsic T_cam_radar, the time offset and (unless --metric)\n"
      "the scale of the camera poses from a recorded radar log and camera egomotion, with no\n"
      "initial guess, and reports their uncertainty and how well the motion excited them.\n"
      "Exit codes: 0 ok, 1 unreadable input or unwritable output, 2 usage, 3 degenerate motion,\n"
      "4 calibration failed (too little or inconsistent data); result.json says why.",
      std::move(specs));
  if (const auto exit_code = command_line.ParseOrExit(args)) {
    if (*exit_code != kExitOk) RemoveStaleResult(command_line.Value("--out"));
    return *exit_code;
  }
  const std::optional<std::string> out_path = command_line.Value("--out");

  const auto radar_path = command_line.String("--radar", std::nullopt);
  const auto camera_path = command_line.String("--camera-poses", std::nullopt);
  const auto out = command_line.String("--out", std::nullopt);
  const auto log_options = ParseRadarLogOptions(command_line, "--radar-format", "--radar-topic");
  const auto window_s = command_line.Double("--time-offset-window", 0.25, 1e-3, 10.0);
  const auto knot_spacing_s = command_line.Double("--knot-spacing", 0.1, 0.01, 2.0);
  const auto residual = command_line.String("--residual", "doppler");
  const auto from_s = command_line.Double("--from", 0.0, 0.0, 1e9);
  const auto to_s = command_line.Double("--to", std::numeric_limits<double>::infinity(), 0.0,
                                        std::numeric_limits<double>::infinity());
  const auto camera_topic = command_line.String("--camera-topic", "");
  const auto doppler_sigma = command_line.Double("--doppler-sigma", 0.05, 1e-4, 10.0);
  if (const Error* error =
          FirstError(radar_path, camera_path, out, log_options, window_s, knot_spacing_s, residual,
                     from_s, to_s, camera_topic, doppler_sigma))
    return UsageFailureWithoutResult(*error, out_path);
  const bool is_bag =
      camera_path->size() > 4 && camera_path->compare(camera_path->size() - 4, 4, ".bag") == 0;
  const auto camera_format = command_line.String("--camera-format", is_bag ? "rosbag" : "tum");
  if (!camera_format.ok()) return UsageFailureWithoutResult(camera_format.error(), out_path);
  if (*camera_format != "tum" && *camera_format != "rosbag") {
    return UsageFailureWithoutResult(
        Error{ErrorCode::kInvalidArgument,
              "calibrate: unknown --camera-format '" + *camera_format + "' (tum, rosbag)"},
        out_path);
  }
  if (*residual != "doppler" && *residual != "ego-velocity") {
    return UsageFailureWithoutResult(
        Error{ErrorCode::kInvalidArgument,
              "calibrate: unknown --residual '" + *residual + "' (doppler, ego-velocity)"},
        out_path);
  }
  if (!(*from_s < *to_s)) {
    return UsageFailureWithoutResult(
        Error{ErrorCode::kInvalidArgument, "calibrate: --from must be < --to"}, out_path);
  }

  calib::CalibrationOptions options;
  options.batch.metric = command_line.Has("--metric");
  options.batch.time_offset_window_s = *window_s;
  options.batch.knot_spacing = DurationFromSeconds(*knot_spacing_s);
  options.batch.radar_residual = *residual == "doppler" ? calib::RadarResidualKind::kDoppler
                                                        : calib::RadarResidualKind::kEgoVelocity;
  options.estimate_doppler_noise = !command_line.Has("--doppler-sigma");
  options.batch.ego_velocity.doppler_sigma_mps = *doppler_sigma;
  options.static_scene.enabled = !command_line.Has("--no-static-scene-check");
  const Progress progress(!command_line.Has("--quiet"));
  options.progress = progress;

  // What this run was asked to read, recorded in result.json whatever happens next; the radar
  // format becomes the one recognised once the log is read.
  calib::CalibrationInputs inputs{*radar_path, replay::ToString(log_options->format), *camera_path,
                                  *camera_format};

  // Side files first: a typo in a prior should not cost the user a long read.
  if (auto prior_path = command_line.Value("--prior")) {
    Result<calib::ExtrinsicPrior> prior = PriorFrom(*prior_path);
    if (!prior.ok())
      return InputFailure("--prior " + prior.error().ToString(), *out, options, inputs);
    options.batch.prior = *prior;
  }
  if (auto guess_path = command_line.Value("--initial-guess")) {
    Result<calib::ExtrinsicFile> guess = calib::ReadExtrinsicFile(*guess_path);
    if (!guess.ok()) {
      return InputFailure("--initial-guess " + guess.error().ToString(), *out, options, inputs);
    }
    calib::CalibrationParameters start;
    start.T_cr = guess->T_cr;
    start.time_offset_s = guess->time_offset_s.value_or(0.0);
    start.scale = options.batch.metric ? 1.0 : guess->scale.value_or(1.0);
    options.initial_guess = start;
  }
  std::optional<calib::ExtrinsicFile> reference;
  if (auto reference_path = command_line.Value("--reference")) {
    Result<calib::ExtrinsicFile> file = calib::ReadExtrinsicFile(*reference_path);
    if (!file.ok()) {
      return InputFailure("--reference " + file.error().ToString(), *out, options, inputs);
    }
    reference = *file;
  }
  if (std::string why; !options.IsValid(&why)) {
    return UsageFailureWithoutResult(Error{ErrorCode::kInvalidArgument, "calibrate: " + why},
                                     out_path);
  }

  progress("reading camera poses " + *camera_path);
  Result<std::vector<StampedPose>> poses =
      ReadCameraPoses(*camera_path, *camera_format, *camera_topic);
  if (!poses.ok()) return InputFailure(poses.error().ToString(), *out, options, inputs);
  progress("reading radar log " + *radar_path);
  Result<replay::RadarLog> radar = replay::ReadRadarLog(*radar_path, *log_options);
  if (!radar.ok()) return InputFailure(radar.error().ToString(), *out, options, inputs);
  inputs.radar_format = replay::ToString(radar->summary.format);

  std::size_t poses_backwards = 0;
  std::size_t radar_backwards = 0;
  if (!poses->empty()) {
    const Timestamp first = poses->front().stamp;
    const Timestamp begin = first + DurationFromSeconds(*from_s);
    const Timestamp end = std::isinf(*to_s) ? Timestamp(std::numeric_limits<std::int64_t>::max())
                                            : first + DurationFromSeconds(*to_s);
    poses_backwards = KeepOrderedWithin(&*poses, begin, end);
    radar_backwards = KeepOrderedWithin(&radar->frames, begin, end);
    if (!poses->empty()) {
      inputs.window_begin_s = poses->front().stamp.seconds();
      inputs.window_end_s = poses->back().stamp.seconds();
    }
  }
  if (poses_backwards + radar_backwards > 0) {
    std::fprintf(stderr,
                 "radcal calibrate: dropped %zu camera poses and %zu radar frames whose stamps "
                 "went backwards\n",
                 poses_backwards, radar_backwards);
  }

  const calib::CalibrationReport report = calib::Calibrate(radar->frames, *poses, options);
  const calib::CalibrationResult& r = report.result;
  if (!WriteResult(*out, report, options, inputs)) return kExitFailure;

  std::printf("radcal calibrate: %s  (%s radar log, %zu frames; %zu camera poses; %s residual)\n",
              calib::ToString(r.status), inputs.radar_format.c_str(), radar->frames.size(),
              poses->size(), calib::ToString(options.batch.radar_residual));
  if (!r.message.empty()) std::printf("  %s\n", r.message.c_str());
  if (r.ok() && r.has_covariance) {
    std::printf("estimate (start: %s)\n", calib::ToString(report.initial_guess_source));
    PrintAnswer(r, options.batch.metric);
    if (reference) PrintComparison(r.parameters, *reference);
  }
  if (!r.identifiability.description.empty()) {
    std::printf("identifiability: %s\n", r.identifiability.description.c_str());
  }
  std::printf(
      "data: radar frames %zu used / %zu rejected, detections %zu used / %zu rejected, "
      "camera poses %zu used / %zu rejected\n",
      r.counts.radar_frames_used, r.counts.radar_frames_rejected, r.counts.detections_used,
      r.counts.detections_rejected, r.counts.camera_poses_used, r.counts.camera_poses_rejected);
  if (!report.static_scene_message.empty()) {
    std::printf("static scene: %s\n", report.static_scene_message.c_str());
  }
  std::printf("radar Doppler noise: %.3f m/s (%s)\n", report.doppler_sigma_mps,
              report.doppler_noise             ? "measured"
              : options.estimate_doppler_noise ? "given: could not be measured"
                                               : "given");
  std::printf("wrote %s\n", out->c_str());
  return ExitCodeOf(r.status);
}

}  // namespace radcal::cli
