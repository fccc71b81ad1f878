// `radcal simulate`: writes a deterministic simulated scenario (radar detections, camera poses)
// with its ground truth, so that every later stage can be run and scored on known answers.
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <system_error>

#include "calibration_json.hpp"
#include "command_line.hpp"
#include "commands.hpp"
#include "radcal/can/ti_can_encoder.hpp"
#include "radcal/geometry/quaternion.hpp"
#include "radcal/geometry/so3.hpp"
#include "radcal/io/atomic_file.hpp"
#include "radcal/io/byte_capture.hpp"
#include "radcal/io/candump.hpp"
#include "radcal/io/decimal_time.hpp"
#include "radcal/io/radar_csv.hpp"
#include "radcal/io/tum_poses.hpp"
#include "radcal/sim/scenario.hpp"
#include "radcal/ti_mmwave/frame_packet.hpp"

namespace radcal::cli {
namespace {

constexpr double kRadToDeg = 57.29577951308232;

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

// The SDK 3.x UART stream of all frames, frames without points included.
std::vector<std::uint8_t> EncodeUartStream(const std::vector<RadarFrame>& frames) {
  std::vector<std::uint8_t> stream;
  if (frames.empty()) return stream;
  for (const RadarFrame& frame : frames) {
    ti_mmwave::PacketEncodeOptions options;
    const double cycles = ToSeconds(frame.stamp - frames.front().stamp) * kCpuCyclesPerSecond;
    options.time_cpu_cycles =
        static_cast<std::uint32_t>(static_cast<std::uint64_t>(std::llround(cycles)));
    const std::vector<std::uint8_t> packet = ti_mmwave::EncodeFramePacket(frame, options);
    stream.insert(stream.end(), packet.begin(), packet.end());
  }
  return stream;
}

// The candump log of all frames in the TI CAN-FD scheme with default IDs, on can0.
Result<std::vector<io::CandumpRecord>> EncodeCanFdLog(const std::vector<RadarFrame>& frames) {
  const can::TiCanOptions options;
  std::vector<io::CandumpRecord> records;
  for (const RadarFrame& frame : frames) {
    const auto packet = ti_mmwave::EncodeFramePacket(frame, ti_mmwave::PacketEncodeOptions{});
    auto frame_records =
        can::EncodeTiCanRecords(packet, options, frame.stamp, kCanFrameSpacing, "can0");
    if (!frame_records.ok()) return frame_records.error();
    records.insert(records.end(), frame_records->begin(), frame_records->end());
  }
  return records;
}

nlohmann::json TruthJson(const sim::Scenario& scenario) {
  const sim::ScenarioTruth& truth = scenario.truth;
  const sim::ScenarioOptions& options = scenario.options;
  return {
      {"T_cam_radar", ExtrinsicJson(truth.T_cr)},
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
}

// Per-frame truth of the radar: the velocity the Doppler encodes, for scoring ego-velocity.
std::string RadarTruthCsv(const sim::Scenario& scenario) {
  std::string text = "timestamp_s,frame,vx,vy,vz,wx,wy,wz,static_points,points\n";
  char numbers[256];
  for (std::size_t i = 0; i < scenario.radar_frames.size(); ++i) {
    const RadarFrame& frame = scenario.radar_frames[i];
    const sim::RadarFrameTruth& truth = scenario.radar_truth[i];
    io::AppendDecimalSeconds(text, frame.stamp);
    std::snprintf(numbers, sizeof(numbers), ",%u,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%zu,%zu\n",
                  frame.frame_number, truth.v_r_mps.x(), truth.v_r_mps.y(), truth.v_r_mps.z(),
                  truth.omega_r_radps.x(), truth.omega_r_radps.y(), truth.omega_r_radps.z(),
                  truth.CountStatic(), frame.points.size());
    text += numbers;
  }
  return text;
}

void PrintSummary(const sim::Scenario& scenario, const std::filesystem::path& out_dir) {
  const sim::ScenarioTruth& truth = scenario.truth;
  std::size_t points = 0;
  std::size_t static_points = 0;
  for (std::size_t i = 0; i < scenario.radar_frames.size(); ++i) {
    points += scenario.radar_frames[i].points.size();
    static_points += scenario.radar_truth[i].CountStatic();
  }
  const Eigen::Vector3d rotvec_deg = geometry::LogSO3(truth.T_cr.R) * kRadToDeg;
  const Eigen::Vector4d q = geometry::ToWxyz(geometry::QuaternionFromRotationMatrix(truth.T_cr.R));
  std::printf("radcal simulate: profile %s, seed %llu, %.1f s, %s\n", sim::ToString(truth.profile),
              static_cast<unsigned long long>(truth.seed), scenario.options.duration_s,
              scenario.options.metric ? "metric camera" : "camera of unknown scale");
  std::printf(
      "truth  T_cr rotation  q_wxyz [%.6f, %.6f, %.6f, %.6f]  (rotation vector deg "
      "[%.3f, %.3f, %.3f])\n",
      q[0], q[1], q[2], q[3], rotvec_deg.x(), rotvec_deg.y(), rotvec_deg.z());
  std::printf("truth  T_cr translation [%.4f, %.4f, %.4f] m\n", truth.T_cr.t.x(), truth.T_cr.t.y(),
              truth.T_cr.t.z());
  std::printf("truth  time offset %.3f ms, scale %.6f\n", ToSeconds(truth.time_offset) * 1e3,
              truth.scale);
  std::printf("radar  %zu frames, %zu detections (%zu static, %zu outliers)\n",
              scenario.radar_frames.size(), points, static_points, points - static_points);
  std::printf("camera %zu poses", scenario.camera_poses.size());
  if (scenario.camera_frames_without_pose > 0) {
    std::printf(", %zu frames without a pose (board not fully in view)",
                scenario.camera_frames_without_pose);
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
  if (const Error* error = FirstError(duration, doppler_sigma, outliers)) {
    return UsageFailure(*error);
  }
  options.duration_s = *duration;
  options.radar.doppler_sigma_mps = *doppler_sigma;
  options.radar.outlier_fraction = *outliers;
  if (std::string why; !options.IsValid(&why)) {
    std::fprintf(stderr, "radcal simulate: invalid scenario: %s\n", why.c_str());
    return kExitUsage;
  }

  sim::Scenario scenario = sim::GenerateScenario(options);
  QuantiseToWireResolution(&scenario.radar_frames);

  const std::filesystem::path dir(*out_dir);
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) {
    return Fail(
        {ErrorCode::kIoError, "cannot create folder " + dir.string() + ": " + ec.message()});
  }
  if (Status s = io::WriteRadarCsv(dir / "radar_detections.csv", scenario.radar_frames); !s.ok()) {
    return Fail(s.error());
  }
  if (Status s = io::WriteFileAtomically(dir / "radar_truth.csv", RadarTruthCsv(scenario));
      !s.ok()) {
    return Fail(s.error());
  }
  if (Status s =
          io::WriteByteCapture(dir / "radar_uart.bin", EncodeUartStream(scenario.radar_frames));
      !s.ok()) {
    return Fail(s.error());
  }
  const auto can_records = EncodeCanFdLog(scenario.radar_frames);
  if (!can_records.ok()) return Fail(can_records.error());
  if (Status s = io::WriteCandumpLog(dir / "radar_canfd.log", *can_records); !s.ok()) {
    return Fail(s.error());
  }
  if (Status s = io::WriteTumPoses(dir / "camera_tum.txt", scenario.camera_poses); !s.ok()) {
    return Fail(s.error());
  }
  // truth.json last: its presence says the folder is complete.
  if (Status s = io::WriteFileAtomically(dir / "truth.json", TruthJson(scenario).dump(2) + "\n");
      !s.ok()) {
    return Fail(s.error());
  }
  PrintSummary(scenario, dir);
  return kExitOk;
}

}  // namespace radcal::cli
