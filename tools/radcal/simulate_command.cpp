// `radcal simulate`: writes a deterministic simulated scenario (radar detections, camera poses)
// with its ground truth, so that every later stage can be run and scored on known answers.
//
// The scenario is generated and written in time order, kChunkSeconds of camera-clock time at a
// time (sim::ScenarioGenerator), each file growing through an io::AtomicFileWriter, so an hour of
// data never sits in memory; the files are the bytes that formatting the whole scenario at once
// gives. They appear under their names at the end, truth.json last: its presence says the folder
// is complete.
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <span>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "command_line.hpp"
#include "commands.hpp"
#include "radcal/calib/calibration_json.hpp"
#include "radcal/can/ti_can_encoder.hpp"
#include "radcal/geometry/quaternion.hpp"
#include "radcal/geometry/so3.hpp"
#include "radcal/io/atomic_file.hpp"
#include "radcal/io/atomic_file_writer.hpp"
#include "radcal/io/candump.hpp"
#include "radcal/io/decimal_time.hpp"
#include "radcal/io/radar_csv.hpp"
#include "radcal/io/tum_poses.hpp"
#include "radcal/sim/scenario.hpp"
#include "radcal/ti_mmwave/frame_packet.hpp"

namespace radcal::cli {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

// Camera-clock seconds generated and written at a time: a few MB of text per file.
constexpr double kChunkSeconds = 10.0;

// The radar's cycle counter rate written into the UART stream (R4F of xwr18xx: 200 MHz), so that a
// raw-capture replay (which stamps frames from this counter) recovers the frame spacing exactly.
constexpr double kCpuCyclesPerSecond = 200e6;
// Spacing of the CAN frames of one radar frame in the candump log: about a 64-byte CAN-FD frame
// at 500 kbit/s arbitration and 2 Mbit/s data.
constexpr Duration kCanFrameSpacing = std::chrono::microseconds(400);

// Every file of one scenario carries the same frames, so they hold only what every transport can
// carry: stamps in whole microseconds (candump logs keep microseconds) and SNR / noise in 0.1 dB
// (the TI side-info TLV). Positions and Doppler are float32 everywhere and stay as simulated.
void QuantiseToWireResolution(std::vector<RadarFrame>* frames) {
  for (RadarFrame& frame : *frames) {
    frame.stamp = Timestamp((frame.stamp.ns() + 500) / 1000 * 1000);
    for (RadarPoint& point : frame.points) {
      point.snr_db = ti_mmwave::DecibelsFromTenths(ti_mmwave::TenthsFromDecibels(point.snr_db));
      point.noise_db = ti_mmwave::DecibelsFromTenths(ti_mmwave::TenthsFromDecibels(point.noise_db));
    }
  }
}

// The SDK 3.x UART packets of frames (frames without points included), their cycle counters
// counted from `first_stamp`, the stamp of the stream's first frame.
std::vector<std::uint8_t> EncodeUartPackets(std::span<const RadarFrame> frames,
                                            Timestamp first_stamp) {
  std::vector<std::uint8_t> stream;
  for (const RadarFrame& frame : frames) {
    ti_mmwave::PacketEncodeOptions options;
    const double cycles = ToSeconds(frame.stamp - first_stamp) * kCpuCyclesPerSecond;
    options.time_cpu_cycles =
        static_cast<std::uint32_t>(static_cast<std::uint64_t>(std::llround(cycles)));
    const std::vector<std::uint8_t> packet = ti_mmwave::EncodeFramePacket(frame, options);
    stream.insert(stream.end(), packet.begin(), packet.end());
  }
  return stream;
}

// The candump log lines of frames in the TI CAN-FD scheme with default IDs, on can0.
Result<std::string> EncodeCanFdLog(std::span<const RadarFrame> frames) {
  const can::TiCanOptions options;
  std::vector<io::CandumpRecord> records;
  for (const RadarFrame& frame : frames) {
    const auto packet = ti_mmwave::EncodeFramePacket(frame, ti_mmwave::PacketEncodeOptions{});
    auto frame_records =
        can::EncodeTiCanRecords(packet, options, frame.stamp, kCanFrameSpacing, "can0");
    if (!frame_records.ok()) return frame_records.error();
    records.insert(records.end(), frame_records->begin(), frame_records->end());
  }
  return io::FormatCandumpLog(records);
}

// Per-frame truth of the radar: the velocity the Doppler encodes, for scoring ego-velocity.
constexpr std::string_view kRadarTruthHeader =
    "timestamp_s,frame,vx,vy,vz,wx,wy,wz,static_points,points\n";

std::string RadarTruthRows(const std::vector<RadarFrame>& frames,
                           const std::vector<sim::RadarFrameTruth>& truths) {
  std::string text;
  char numbers[256];
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const RadarFrame& frame = frames[i];
    const sim::RadarFrameTruth& truth = truths[i];
    io::AppendDecimalSeconds(text, frame.stamp);
    std::snprintf(numbers, sizeof(numbers), ",%u,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%zu,%zu\n",
                  frame.frame_number, truth.v_r_mps.x(), truth.v_r_mps.y(), truth.v_r_mps.z(),
                  truth.omega_r_radps.x(), truth.omega_r_radps.y(), truth.omega_r_radps.z(),
                  truth.CountStatic(), frame.points.size());
    text += numbers;
  }
  return text;
}

Error InFile(const std::filesystem::path& path, const Error& error) {
  return Error{error.code, path.string() + ": " + error.message};
}

// The five data files of a scenario, appended to chunk by chunk. Each chunk is formatted by the
// same writer as a whole scenario would be; what joins two chunks (the CSV header, the UART cycle
// counter origin, the order checks the formatters make inside one chunk) is carried over here, so
// the files are byte for byte those of the whole scenario formatted at once.
class ScenarioFiles {
 public:
  static Result<ScenarioFiles> Create(const std::filesystem::path& dir) {
    auto detections = io::AtomicFileWriter::Create(dir / "radar_detections.csv");
    if (!detections.ok()) return detections.error();
    auto radar_truth = io::AtomicFileWriter::Create(dir / "radar_truth.csv");
    if (!radar_truth.ok()) return radar_truth.error();
    auto uart = io::AtomicFileWriter::Create(dir / "radar_uart.bin");
    if (!uart.ok()) return uart.error();
    auto canfd = io::AtomicFileWriter::Create(dir / "radar_canfd.log");
    if (!canfd.ok()) return canfd.error();
    auto camera = io::AtomicFileWriter::Create(dir / "camera_tum.txt");
    if (!camera.ok()) return camera.error();
    ScenarioFiles files(std::move(*detections), std::move(*radar_truth), std::move(*uart),
                        std::move(*canfd), std::move(*camera));
    if (Status s = files.radar_truth_.Append(kRadarTruthHeader); !s.ok()) return s.error();
    return files;
  }

  /// Appends one chunk, whose radar frames are already at wire resolution.
  Status Append(const sim::ScenarioChunk& chunk) {
    if (Status s = AppendDetections(chunk.radar_frames); !s.ok()) return s;
    if (Status s = radar_truth_.Append(RadarTruthRows(chunk.radar_frames, chunk.radar_truth));
        !s.ok()) {
      return s;
    }
    if (!chunk.radar_frames.empty()) {
      if (!first_radar_stamp_) first_radar_stamp_ = chunk.radar_frames.front().stamp;
      if (Status s = uart_.Append(EncodeUartPackets(chunk.radar_frames, *first_radar_stamp_));
          !s.ok()) {
        return s;
      }
    }
    const Result<std::string> can_lines = EncodeCanFdLog(chunk.radar_frames);
    if (!can_lines.ok()) return InFile(canfd_.path(), can_lines.error());
    if (Status s = canfd_.Append(*can_lines); !s.ok()) return s;
    return AppendPoses(chunk.camera_poses);
  }

  /// Puts every file under its name.
  Status Commit() {
    for (io::AtomicFileWriter* file : {&detections_, &radar_truth_, &uart_, &canfd_, &camera_}) {
      if (Status s = file->Commit(); !s.ok()) return s;
    }
    return Status::Ok();
  }

 private:
  ScenarioFiles(io::AtomicFileWriter detections, io::AtomicFileWriter radar_truth,
                io::AtomicFileWriter uart, io::AtomicFileWriter canfd, io::AtomicFileWriter camera)
      : detections_(std::move(detections)),
        radar_truth_(std::move(radar_truth)),
        uart_(std::move(uart)),
        canfd_(std::move(canfd)),
        camera_(std::move(camera)) {}

  Status AppendDetections(const std::vector<RadarFrame>& frames) {
    const RadarFrame* first = nullptr;
    for (const RadarFrame& frame : frames) {
      if (!frame.points.empty()) {
        first = &frame;
        break;
      }
    }
    // What io::FormatRadarCsv checks between consecutive frames, across the chunk boundary.
    if (first != nullptr && last_csv_frame_) {
      if (first->stamp <= last_csv_frame_->first ||
          first->frame_number == last_csv_frame_->second) {
        return Error{ErrorCode::kInvalidArgument,
                     detections_.path().string() + ": frame " +
                         std::to_string(first->frame_number) +
                         " is not after the previous frame or repeats its number"};
      }
    }
    Result<std::string> text = io::FormatRadarCsv(frames);
    if (!text.ok()) return InFile(detections_.path(), text.error());
    // Every chunk's text starts with the header; the file has it once.
    const std::size_t header_size = io::kRadarCsvHeader.size() + 1;
    const std::string_view rows = detections_.size() == 0
                                      ? std::string_view(*text)
                                      : std::string_view(*text).substr(header_size);
    if (Status s = detections_.Append(rows); !s.ok()) return s;
    for (auto it = frames.rbegin(); it != frames.rend(); ++it) {
      if (!it->points.empty()) {
        last_csv_frame_ = std::make_pair(it->stamp, it->frame_number);
        break;
      }
    }
    return Status::Ok();
  }

  Status AppendPoses(const std::vector<StampedPose>& poses) {
    if (poses.empty()) return Status::Ok();
    // io::FormatTumPoses writes segment markers when any pose of its input has a segment other
    // than 0, which chunk by chunk would differ from the whole file; simulated poses have none.
    for (const StampedPose& pose : poses) {
      if (pose.segment != 0) {
        return Error{ErrorCode::kInvalidArgument,
                     camera_.path().string() + ": simulated poses carry no scale segments"};
      }
    }
    if (last_pose_stamp_ && poses.front().stamp <= *last_pose_stamp_) {
      return Error{ErrorCode::kInvalidArgument, camera_.path().string() + ": timestamp " +
                                                    io::FormatDecimalSeconds(poses.front().stamp) +
                                                    " is not after " +
                                                    io::FormatDecimalSeconds(*last_pose_stamp_)};
    }
    Result<std::string> text = io::FormatTumPoses(poses);
    if (!text.ok()) return InFile(camera_.path(), text.error());
    if (Status s = camera_.Append(*text); !s.ok()) return s;
    last_pose_stamp_ = poses.back().stamp;
    return Status::Ok();
  }

  io::AtomicFileWriter detections_;
  io::AtomicFileWriter radar_truth_;
  io::AtomicFileWriter uart_;
  io::AtomicFileWriter canfd_;
  io::AtomicFileWriter camera_;
  std::optional<Timestamp> first_radar_stamp_;
  std::optional<std::pair<Timestamp, std::uint32_t>> last_csv_frame_;  // stamp, frame number
  std::optional<Timestamp> last_pose_stamp_;
};

nlohmann::json Vector3Json(const Eigen::Vector3d& v) {
  return nlohmann::json::array({v.x(), v.y(), v.z()});
}

// The knock as the user gave it, so that truth.json repeats the numbers of the command line.
struct KnockArguments {
  double at_s = 0.0;
  double rotation_deg = 0.0;
  double translation_m = 0.0;
};

nlohmann::json TruthJson(const sim::ScenarioTruth& truth, const sim::ScenarioOptions& options,
                         const std::optional<KnockArguments>& knock) {
  nlohmann::json json = {
      {"T_cam_radar", calib::ExtrinsicJson(truth.T_cr)},
      {"time_offset_s", ToSeconds(truth.time_offset)},
      {"scale", truth.scale},
      {"profile", sim::ToString(truth.profile)},
      {"seed", truth.seed},
      {"duration_s", options.duration_s},
      {"metric", options.metric},
      {"radar_rate_hz", options.radar.rate_hz},
      {"camera_rate_hz", options.camera.rate_hz},
      {"doppler_sigma_mps", options.radar.doppler_sigma_mps},
      {"outlier_fraction", options.radar.outlier_fraction},
  };
  if (knock && truth.knock) {
    json["knock"] = {
        {"at_s", knock->at_s},
        {"at_camera_time_s", truth.knock->t_camera_clock.seconds()},
        {"rotation_deg", knock->rotation_deg},
        {"translation_m", knock->translation_m},
        {"axis", Vector3Json(truth.knock->axis_c)},
        {"translation_direction", Vector3Json(truth.knock->direction_c)},
        {"T_cam_radar_after", calib::ExtrinsicJson(truth.knock->T_cr_after)},
    };
  }
  return json;
}

// What the summary counts over the whole scenario.
struct Totals {
  std::size_t radar_frames = 0;
  std::size_t points = 0;
  std::size_t static_points = 0;
  std::size_t camera_poses = 0;
  std::size_t camera_frames_without_pose = 0;

  void Add(const sim::ScenarioChunk& chunk) {
    radar_frames += chunk.radar_frames.size();
    for (std::size_t i = 0; i < chunk.radar_frames.size(); ++i) {
      points += chunk.radar_frames[i].points.size();
      static_points += chunk.radar_truth[i].CountStatic();
    }
    camera_poses += chunk.camera_poses.size();
    camera_frames_without_pose += chunk.camera_frames_without_pose;
  }
};

void PrintMounting(const char* label, const geometry::SE3<double>& T_cr) {
  const Eigen::Vector3d rotvec_deg = geometry::LogSO3(T_cr.R) * kRadToDeg;
  const Eigen::Vector4d q = geometry::ToWxyz(geometry::QuaternionFromRotationMatrix(T_cr.R));
  std::printf(
      "%s rotation  q_wxyz [%.6f, %.6f, %.6f, %.6f]  (rotation vector deg "
      "[%.3f, %.3f, %.3f])\n",
      label, q[0], q[1], q[2], q[3], rotvec_deg.x(), rotvec_deg.y(), rotvec_deg.z());
  std::printf("%s translation [%.4f, %.4f, %.4f] m\n", label, T_cr.t.x(), T_cr.t.y(), T_cr.t.z());
}

void PrintSummary(const sim::ScenarioGenerator& generator, const Totals& totals,
                  const std::optional<KnockArguments>& knock,
                  const std::filesystem::path& out_dir) {
  const sim::ScenarioTruth& truth = generator.truth();
  const sim::ScenarioOptions& options = generator.options();
  std::printf("radcal simulate: profile %s, seed %llu, %.1f s, %s\n", sim::ToString(truth.profile),
              static_cast<unsigned long long>(truth.seed), options.duration_s,
              options.metric ? "metric camera" : "camera of unknown scale");
  PrintMounting("truth  T_cr", truth.T_cr);
  std::printf("truth  time offset %.3f ms, scale %.6f\n", ToSeconds(truth.time_offset) * 1e3,
              truth.scale);
  if (knock && truth.knock) {
    const Eigen::Vector3d& axis = truth.knock->axis_c;
    std::printf("knock  at %.3f s: %.3f deg about [%.4f, %.4f, %.4f], %.4f m; after it\n",
                knock->at_s, knock->rotation_deg, axis.x(), axis.y(), axis.z(),
                knock->translation_m);
    PrintMounting("knock  T_cr", truth.knock->T_cr_after);
  }
  std::printf("radar  %zu frames, %zu detections (%zu static, %zu outliers)\n", totals.radar_frames,
              totals.points, totals.static_points, totals.points - totals.static_points);
  std::printf("camera %zu poses", totals.camera_poses);
  if (totals.camera_frames_without_pose > 0) {
    std::printf(", %zu frames without a pose (board not fully in view)",
                totals.camera_frames_without_pose);
  }
  std::printf(
      "\nwrote  %s/{truth.json, radar_detections.csv, radar_truth.csv, radar_uart.bin, "
      "radar_canfd.log, camera_tum.txt}\n",
      out_dir.string().c_str());
}

int Fail(const Error& error) {
  std::fprintf(stderr, "radcal simulate: %s\n", error.ToString().c_str());
  return kExitFailure;
}

}  // namespace

int RunSimulate(const Arguments& args) {
  CommandLine command_line(
      "simulate",
      "Simulates radar detections and camera poses of a moving radar-camera rig with a known\n"
      "extrinsic T_cr, time offset and scale, and writes them with their ground truth.",
      {
          {"--profile", "NAME", "handheld | agile | vehicle (required)"},
          {"--seed", "N", "random seed; the same seed gives identical files (required)"},
          {"--duration", "S", "length of the scenario in seconds (default 60)"},
          {"--metric", "", "metric camera poses (scale 1); default: unknown scale"},
          {"--doppler-sigma", "MPS", "Doppler noise standard deviation in m/s (default 0.05)"},
          {"--outliers", "FRACTION", "share of detections that are outliers (default 0.1)"},
          {"--camera", "SOURCE",
           "poses | checkerboard: camera poses from the truth, or by PnP on "
           "a virtual checkerboard (default poses)"},
          {"--knock-at", "S",
           "knock the radar mounting S seconds after the start (camera clock, inside the "
           "duration); radar frames from then on see the knocked mounting (default: no knock)"},
          {"--knock-deg", "D",
           "rotation of the knock about a random axis, in degrees (default 0; needs --knock-at)"},
          {"--knock-m", "M",
           "shift of the knock along a random direction, in metres (default 0; needs "
           "--knock-at)"},
          {"--out", "DIR", "output folder, created if missing (required)"},
      });
  if (const auto exit_code = command_line.ParseOrExit(args)) return *exit_code;

  const auto profile_name = command_line.String("--profile", std::nullopt);
  const auto seed = command_line.Unsigned("--seed", std::nullopt);
  const auto out_dir = command_line.String("--out", std::nullopt);
  const auto camera_source = command_line.String("--camera", "poses");
  if (const Error* error = FirstError(profile_name, seed, out_dir, camera_source))
    return UsageFailure(*error);
  const auto profile = sim::TrajectoryProfileFromString(*profile_name);
  if (!profile) {
    std::fprintf(stderr, "radcal simulate: unknown --profile '%s' (handheld, agile, vehicle)\n",
                 profile_name->c_str());
    return kExitUsage;
  }
  if (*camera_source != "poses" && *camera_source != "checkerboard") {
    std::fprintf(stderr, "radcal simulate: unknown --camera '%s' (poses, checkerboard)\n",
                 camera_source->c_str());
    return kExitUsage;
  }

  sim::ScenarioOptions options = sim::ScenarioOptions::ForProfile(*profile, *seed);
  options.metric = command_line.Has("--metric");
  if (*camera_source == "checkerboard")
    options.camera.source = sim::CameraPoseSource::kCheckerboardPnp;
  const auto duration = command_line.Double("--duration", options.duration_s, 1.0, 3600.0);
  const auto doppler_sigma =
      command_line.Double("--doppler-sigma", options.radar.doppler_sigma_mps, 0.0, 5.0);
  const auto outliers = command_line.Double("--outliers", options.radar.outlier_fraction, 0.0, 0.9);
  const auto knock_at = command_line.Double("--knock-at", 0.0, 0.0, 3600.0);
  const auto knock_deg = command_line.Double("--knock-deg", 0.0, 0.0, 180.0);
  const auto knock_m = command_line.Double("--knock-m", 0.0, 0.0, 1.0);
  if (const Error* error =
          FirstError(duration, doppler_sigma, outliers, knock_at, knock_deg, knock_m)) {
    return UsageFailure(*error);
  }
  options.duration_s = *duration;
  options.radar.doppler_sigma_mps = *doppler_sigma;
  options.radar.outlier_fraction = *outliers;
  std::optional<KnockArguments> knock;
  if (command_line.Has("--knock-at")) {
    knock = KnockArguments{*knock_at, *knock_deg, *knock_m};
    options.knock =
        sim::MountingKnock{knock->at_s, knock->rotation_deg / kRadToDeg, knock->translation_m};
  } else if (command_line.Has("--knock-deg") || command_line.Has("--knock-m")) {
    std::fprintf(stderr, "radcal simulate: --knock-deg and --knock-m need --knock-at\n");
    return kExitUsage;
  }
  if (std::string why; !options.IsValid(&why)) {
    std::fprintf(stderr, "radcal simulate: invalid scenario: %s\n", why.c_str());
    return kExitUsage;
  }

  const std::filesystem::path dir(*out_dir);
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) {
    return Fail(
        {ErrorCode::kIoError, "cannot create folder " + dir.string() + ": " + ec.message()});
  }
  Result<ScenarioFiles> files = ScenarioFiles::Create(dir);
  if (!files.ok()) return Fail(files.error());

  sim::ScenarioGenerator generator(options);
  Totals totals;
  while (!generator.done()) {
    sim::ScenarioChunk chunk =
        generator.GenerateUntil(generator.generated_until_s() + kChunkSeconds);
    QuantiseToWireResolution(&chunk.radar_frames);
    if (Status s = files->Append(chunk); !s.ok()) return Fail(s.error());
    totals.Add(chunk);
  }
  if (Status s = files->Commit(); !s.ok()) return Fail(s.error());
  // truth.json last: its presence says the folder is complete.
  if (Status s = io::WriteFileAtomically(
          dir / "truth.json", TruthJson(generator.truth(), options, knock).dump(2) + "\n");
      !s.ok()) {
    return Fail(s.error());
  }
  PrintSummary(generator, totals, knock, dir);
  return kExitOk;
}

}  // namespace radcal::cli
