// End-to-end tests of `radcal simulate`: the real executable, its files, its exit codes.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "radcal/calib/calibration_json.hpp"
#include "radcal/can/ti_can_encoder.hpp"
#include "radcal/geometry/so3.hpp"
#include "radcal/io/candump.hpp"
#include "radcal/io/decimal_time.hpp"
#include "radcal/io/radar_csv.hpp"
#include "radcal/io/tum_poses.hpp"
#include "radcal/sim/scenario.hpp"
#include "radcal/ti_mmwave/frame_packet.hpp"
#include "run_radcal.hpp"

namespace radcal {
namespace {

namespace fs = std::filesystem;
using testing_support::ReadAll;
using testing_support::RunRadcal;

class SimulateCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("radcal_simulate_test_" + std::to_string(getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(SimulateCommand, WritesTruthDetectionsAndPosesThatTheReadersAccept) {
  std::string output;
  ASSERT_EQ(RunRadcal("simulate --profile handheld --seed 7 --duration 5 --out " + dir_.string(),
                      &output),
            0)
      << output;
  EXPECT_NE(output.find("profile handheld, seed 7"), std::string::npos) << output;

  const nlohmann::json truth = nlohmann::json::parse(ReadAll(dir_ / "truth.json"));
  for (const char* key : {"T_cam_radar", "time_offset_s", "scale", "profile", "seed"}) {
    EXPECT_TRUE(truth.contains(key)) << key;
  }
  EXPECT_EQ(truth["profile"], "handheld");
  EXPECT_EQ(truth["seed"], 7);
  Eigen::Matrix3d R_cr;
  for (int i = 0; i < 3; ++i) {
    const nlohmann::json& row = truth["T_cam_radar"]["rotation_matrix"][i];
    ASSERT_EQ(row.size(), 3u);
    for (int j = 0; j < 3; ++j) R_cr(i, j) = row[j].get<double>();
  }
  EXPECT_LT((R_cr * R_cr.transpose() - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  EXPECT_NEAR(R_cr.determinant(), 1.0, 1e-12);
  // Unknown-scale mode by default: the scale is drawn, not 1.
  EXPECT_NE(truth["scale"].get<double>(), 1.0);

  const auto frames = io::ReadRadarCsv(dir_ / "radar_detections.csv");
  ASSERT_TRUE(frames.ok()) << frames.error().ToString();
  // 5 s at 20 Hz; frames without any detection cannot appear in the CSV.
  EXPECT_GE(frames->size(), 95u);
  EXPECT_LE(frames->size(), 100u);
  const auto poses = io::ReadTumPoses(dir_ / "camera_tum.txt");
  ASSERT_TRUE(poses.ok()) << poses.error().ToString();
  EXPECT_EQ(poses->size(), 150u);  // 5 s at 30 Hz
}

TEST_F(SimulateCommand, SameSeedGivesIdenticalFilesAndAnotherSeedDoesNot) {
  const std::string common = "simulate --profile agile --duration 3 --out ";
  ASSERT_EQ(RunRadcal(common + (dir_ / "a").string() + " --seed 11"), 0);
  ASSERT_EQ(RunRadcal(common + (dir_ / "b").string() + " --seed 11"), 0);
  ASSERT_EQ(RunRadcal(common + (dir_ / "c").string() + " --seed 12"), 0);
  for (const char* file : {"truth.json", "radar_detections.csv", "camera_tum.txt"}) {
    const std::string a = ReadAll(dir_ / "a" / file);
    EXPECT_FALSE(a.empty()) << file;
    EXPECT_EQ(a, ReadAll(dir_ / "b" / file)) << file;
    EXPECT_NE(a, ReadAll(dir_ / "c" / file)) << file;
  }
}

TEST_F(SimulateCommand, MetricFlagFixesTheScaleToOne) {
  ASSERT_EQ(
      RunRadcal("simulate --profile vehicle --seed 2 --duration 2 --metric --out " + dir_.string()),
      0);
  const nlohmann::json truth = nlohmann::json::parse(ReadAll(dir_ / "truth.json"));
  EXPECT_EQ(truth["scale"].get<double>(), 1.0);
  EXPECT_EQ(truth["profile"], "vehicle");
}

TEST_F(SimulateCommand, NoiseAndOutlierOptionsReachTheScenario) {
  ASSERT_EQ(RunRadcal("simulate --profile handheld --seed 3 --duration 2 --doppler-sigma 0.2 "
                      "--outliers 0 --out " +
                      dir_.string()),
            0);
  const nlohmann::json truth = nlohmann::json::parse(ReadAll(dir_ / "truth.json"));
  EXPECT_EQ(truth["doppler_sigma_mps"].get<double>(), 0.2);
  EXPECT_EQ(truth["outlier_fraction"].get<double>(), 0.0);
  // With no outliers every detection is static: the per-frame truth counts agree.
  std::istringstream rows(ReadAll(dir_ / "radar_truth.csv"));
  std::string line;
  std::getline(rows, line);
  EXPECT_EQ(line, "timestamp_s,frame,vx,vy,vz,wx,wy,wz,static_points,points");
  int checked = 0;
  while (std::getline(rows, line)) {
    const auto points_comma = line.rfind(',');
    const auto static_comma = line.rfind(',', points_comma - 1);
    EXPECT_EQ(line.substr(static_comma + 1, points_comma - static_comma - 1),
              line.substr(points_comma + 1))
        << line;
    ++checked;
  }
  EXPECT_EQ(checked, 40);
}

TEST_F(SimulateCommand, UsageErrorsExitWithTwoAndNameTheProblem) {
  std::string output;
  EXPECT_EQ(RunRadcal("simulate --profile handheld --out " + dir_.string(), &output), 2);
  EXPECT_NE(output.find("--seed is required"), std::string::npos) << output;
  EXPECT_EQ(RunRadcal("simulate --profile boat --seed 1 --out " + dir_.string(), &output), 2);
  EXPECT_NE(output.find("unknown --profile 'boat'"), std::string::npos) << output;
  EXPECT_EQ(RunRadcal("simulate --profile agile --seed 1 --duration abc --out x", &output), 2);
  EXPECT_NE(output.find("--duration expects a number, got 'abc'"), std::string::npos) << output;
  EXPECT_EQ(RunRadcal("simulate --profile agile --seed 1 --outliers 1.5 --out x", &output), 2);
  EXPECT_NE(output.find("--outliers must be in [0, 0.9]"), std::string::npos) << output;
  EXPECT_EQ(RunRadcal("simulate --profile agile --seed 1 --wrong --out x", &output), 2);
  EXPECT_NE(output.find("unknown option '--wrong'"), std::string::npos) << output;
  EXPECT_EQ(RunRadcal("frobnicate", &output), 2);
  EXPECT_FALSE(fs::exists(dir_));
}

// The files `radcal simulate` wrote before it streamed: the whole scenario generated at once and
// each file formatted from all of its frames in one call. Kept here as the reference the streamed
// files must equal byte for byte.
struct WholeScenarioFiles {
  std::string detections_csv;
  std::string radar_truth_csv;
  std::vector<std::uint8_t> uart;
  std::string canfd_log;
  std::string camera_tum;
};

WholeScenarioFiles FormatWholeScenario(const sim::ScenarioOptions& options) {
  sim::Scenario scenario = sim::GenerateScenario(options);
  for (RadarFrame& frame : scenario.radar_frames) {
    frame.stamp = Timestamp((frame.stamp.ns() + 500) / 1000 * 1000);
    for (RadarPoint& point : frame.points) {
      point.snr_db = ti_mmwave::DecibelsFromTenths(ti_mmwave::TenthsFromDecibels(point.snr_db));
      point.noise_db = ti_mmwave::DecibelsFromTenths(ti_mmwave::TenthsFromDecibels(point.noise_db));
    }
  }
  WholeScenarioFiles files;
  files.detections_csv = io::FormatRadarCsv(scenario.radar_frames).value();
  files.radar_truth_csv = "timestamp_s,frame,vx,vy,vz,wx,wy,wz,static_points,points\n";
  std::vector<io::CandumpRecord> can_records;
  for (std::size_t i = 0; i < scenario.radar_frames.size(); ++i) {
    const RadarFrame& frame = scenario.radar_frames[i];
    const sim::RadarFrameTruth& truth = scenario.radar_truth[i];
    io::AppendDecimalSeconds(files.radar_truth_csv, frame.stamp);
    char numbers[256];
    std::snprintf(numbers, sizeof(numbers), ",%u,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%zu,%zu\n",
                  frame.frame_number, truth.v_r_mps.x(), truth.v_r_mps.y(), truth.v_r_mps.z(),
                  truth.omega_r_radps.x(), truth.omega_r_radps.y(), truth.omega_r_radps.z(),
                  truth.CountStatic(), frame.points.size());
    files.radar_truth_csv += numbers;
    ti_mmwave::PacketEncodeOptions uart_options;
    const double cycles = ToSeconds(frame.stamp - scenario.radar_frames.front().stamp) * 200e6;
    uart_options.time_cpu_cycles =
        static_cast<std::uint32_t>(static_cast<std::uint64_t>(std::llround(cycles)));
    const std::vector<std::uint8_t> packet = ti_mmwave::EncodeFramePacket(frame, uart_options);
    files.uart.insert(files.uart.end(), packet.begin(), packet.end());
    const auto records =
        can::EncodeTiCanRecords(ti_mmwave::EncodeFramePacket(frame), can::TiCanOptions{},
                                frame.stamp, std::chrono::microseconds(400), "can0")
            .value();
    can_records.insert(can_records.end(), records.begin(), records.end());
  }
  files.canfd_log = io::FormatCandumpLog(can_records).value();
  files.camera_tum = io::FormatTumPoses(scenario.camera_poses).value();
  return files;
}

// 21 s and 11 s are three and two stretches of the 10 s the command generates at a time, and the
// checkerboard camera adds covariance lines and instants without a pose.
TEST_F(SimulateCommand, StreamedFilesAreTheBytesOfTheWholeScenarioFormattedAtOnce) {
  struct Case {
    std::string arguments;
    sim::ScenarioOptions options;
  };
  std::vector<Case> cases;
  sim::ScenarioOptions handheld =
      sim::ScenarioOptions::ForProfile(sim::TrajectoryProfile::kHandheld, 7);
  handheld.metric = false;
  handheld.duration_s = 21.0;
  cases.push_back({"--profile handheld --seed 7 --duration 21", handheld});
  sim::ScenarioOptions vehicle =
      sim::ScenarioOptions::ForProfile(sim::TrajectoryProfile::kVehicle, 8);
  vehicle.metric = true;
  vehicle.duration_s = 11.0;
  vehicle.radar.outlier_fraction = 0.3;
  cases.push_back({"--profile vehicle --seed 8 --duration 11 --metric --outliers 0.3", vehicle});
  sim::ScenarioOptions board = sim::ScenarioOptions::ForProfile(sim::TrajectoryProfile::kAgile, 9);
  board.metric = false;
  board.duration_s = 11.0;
  board.camera.source = sim::CameraPoseSource::kCheckerboardPnp;
  cases.push_back({"--profile agile --seed 9 --duration 11 --camera checkerboard", board});

  for (std::size_t c = 0; c < cases.size(); ++c) {
    const fs::path out = dir_ / std::to_string(c);
    std::string output;
    ASSERT_EQ(RunRadcal("simulate " + cases[c].arguments + " --out " + out.string(), &output), 0)
        << output;
    const WholeScenarioFiles whole = FormatWholeScenario(cases[c].options);
    EXPECT_EQ(ReadAll(out / "radar_detections.csv"), whole.detections_csv) << cases[c].arguments;
    EXPECT_EQ(ReadAll(out / "radar_truth.csv"), whole.radar_truth_csv) << cases[c].arguments;
    EXPECT_EQ(ReadAll(out / "radar_uart.bin"), std::string(whole.uart.begin(), whole.uart.end()))
        << cases[c].arguments;
    EXPECT_EQ(ReadAll(out / "radar_canfd.log"), whole.canfd_log) << cases[c].arguments;
    EXPECT_EQ(ReadAll(out / "camera_tum.txt"), whole.camera_tum) << cases[c].arguments;
    EXPECT_GT(whole.detections_csv.size(), 100000u);
    // Nothing but the six files: every temporary was renamed.
    std::size_t entries = 0;
    for ([[maybe_unused]] const auto& entry : fs::directory_iterator(out)) ++entries;
    EXPECT_EQ(entries, 6u);
  }
}

/// radar_truth.csv as frame number -> row fields after the frame number (v, omega, counts).
std::map<std::uint32_t, std::string> RadarTruthRows(const std::string& text) {
  std::map<std::uint32_t, std::string> rows;
  std::istringstream lines(text);
  std::string line;
  std::getline(lines, line);
  while (std::getline(lines, line)) {
    const auto first = line.find(',');
    const auto second = line.find(',', first + 1);
    rows[static_cast<std::uint32_t>(std::stoul(line.substr(first + 1, second - first - 1)))] =
        line.substr(second + 1);
  }
  return rows;
}

/// Radar frames by frame number.
std::map<std::uint32_t, RadarFrame> FramesByNumber(const fs::path& csv) {
  Result<std::vector<RadarFrame>> read = io::ReadRadarCsv(csv);
  std::map<std::uint32_t, RadarFrame> frames;
  if (!read.ok()) {
    ADD_FAILURE() << read.error().ToString();
    return frames;
  }
  for (RadarFrame& frame : *read) frames[frame.frame_number] = std::move(frame);
  return frames;
}

// Without outliers and Doppler noise every detection is static, so the velocity radar_truth.csv
// gives a frame must explain its Dopplers to the angle noise (about |v| x 0.02); the RMS of the
// residuals over the frames after the knock, against the knocked run's truth and against the
// unknocked run's.
double DopplerRms(const std::map<std::uint32_t, RadarFrame>& frames,
                  const std::map<std::uint32_t, std::string>& truth, std::uint32_t from_frame) {
  double sum_sq = 0.0;
  std::size_t n = 0;
  for (const auto& [number, frame] : frames) {
    if (number < from_frame) continue;
    Eigen::Vector3d v;
    std::sscanf(truth.at(number).c_str(), "%lf,%lf,%lf", &v.x(), &v.y(), &v.z());
    for (const RadarPoint& p : frame.points) {
      const Eigen::Vector3d u = Eigen::Vector3f(p.x_m, p.y_m, p.z_m).cast<double>().normalized();
      const double residual = static_cast<double>(p.doppler_mps) + u.dot(v);
      sum_sq += residual * residual;
      ++n;
    }
  }
  return std::sqrt(sum_sq / static_cast<double>(n));
}

TEST_F(SimulateCommand, KnockChangesOnlyTheRadarFramesAfterItAndIsInTheTruth) {
  const std::string common =
      "simulate --profile handheld --seed 5 --duration 8 --outliers 0 --doppler-sigma 0 --out ";
  std::string output;
  ASSERT_EQ(RunRadcal(common + (dir_ / "plain").string(), &output), 0) << output;
  ASSERT_EQ(RunRadcal(common + (dir_ / "knocked").string() +
                          " --knock-at 3 --knock-deg 12 --knock-m 0.04",
                      &output),
            0)
      << output;
  EXPECT_NE(output.find("knock  at 3.000 s: 12.000 deg"), std::string::npos) << output;

  // The camera does not see the knock.
  EXPECT_EQ(ReadAll(dir_ / "knocked" / "camera_tum.txt"),
            ReadAll(dir_ / "plain" / "camera_tum.txt"));

  const nlohmann::json truth = nlohmann::json::parse(ReadAll(dir_ / "knocked" / "truth.json"));
  const nlohmann::json plain_truth = nlohmann::json::parse(ReadAll(dir_ / "plain" / "truth.json"));
  EXPECT_EQ(truth["T_cam_radar"], plain_truth["T_cam_radar"]);
  EXPECT_FALSE(plain_truth.contains("knock"));
  ASSERT_TRUE(truth.contains("knock"));
  const nlohmann::json& knock = truth["knock"];
  EXPECT_EQ(knock["at_s"].get<double>(), 3.0);
  EXPECT_EQ(knock["at_camera_time_s"].get<double>(), 1700000003.0);
  EXPECT_EQ(knock["rotation_deg"].get<double>(), 12.0);
  EXPECT_EQ(knock["translation_m"].get<double>(), 0.04);
  Eigen::Vector3d axis;
  for (int i = 0; i < 3; ++i) axis[i] = knock["axis"][i].get<double>();
  EXPECT_NEAR(axis.norm(), 1.0, 1e-12);

  // truth.json itself reads back as the initial mounting, and its knock object as the mounting
  // after the knock: 12 deg about `axis`, 4 cm away.
  const auto before = calib::ReadExtrinsicFile(dir_ / "knocked" / "truth.json");
  ASSERT_TRUE(before.ok()) << before.error().ToString();
  {
    std::ofstream after_file(dir_ / "after.json");
    after_file << nlohmann::json{{"T_cam_radar", knock["T_cam_radar_after"]}}.dump(2);
  }
  const auto after = calib::ReadExtrinsicFile(dir_ / "after.json");
  ASSERT_TRUE(after.ok()) << after.error().ToString();
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(after->T_cr.t[i], knock["T_cam_radar_after"]["translation_m"][i].get<double>());
    for (int j = 0; j < 3; ++j) {
      EXPECT_EQ(after->T_cr.R(i, j),
                knock["T_cam_radar_after"]["rotation_matrix"][i][j].get<double>());
    }
  }
  EXPECT_LT((geometry::LogSO3<double>(after->T_cr.R * before->T_cr.R.transpose()) -
             12.0 * std::numbers::pi / 180.0 * axis)
                .norm(),
            1e-9);
  EXPECT_NEAR((after->T_cr.t - before->T_cr.t).norm(), 0.04, 1e-12);

  // Radar frames measured before camera time 3 s (stamp + tau < start + 3 s) are those of the
  // unknocked run; from there on every frame differs, and its truth velocity is the one its
  // Dopplers show, not the unknocked one.
  const auto plain_frames = FramesByNumber(dir_ / "plain" / "radar_detections.csv");
  const auto knocked_frames = FramesByNumber(dir_ / "knocked" / "radar_detections.csv");
  const auto plain_rows = RadarTruthRows(ReadAll(dir_ / "plain" / "radar_truth.csv"));
  const auto knocked_rows = RadarTruthRows(ReadAll(dir_ / "knocked" / "radar_truth.csv"));
  ASSERT_EQ(plain_rows.size(), knocked_rows.size());
  const double tau_s = truth["time_offset_s"].get<double>();
  std::uint32_t first_after = 0;
  std::size_t same_before = 0;
  for (const auto& [number, frame] : plain_frames) {
    const double camera_time_s = frame.stamp.seconds() + tau_s - 1700000000.0;
    ASSERT_TRUE(knocked_frames.count(number)) << number;
    if (camera_time_s < 3.0 - 1e-3) {
      EXPECT_EQ(knocked_frames.at(number), frame) << number;
      EXPECT_EQ(knocked_rows.at(number), plain_rows.at(number)) << number;
      ++same_before;
    } else if (camera_time_s > 3.0 + 1e-3) {
      EXPECT_NE(knocked_frames.at(number), frame) << number;
      EXPECT_NE(knocked_rows.at(number), plain_rows.at(number)) << number;
      if (first_after == 0) first_after = number;
    }
  }
  EXPECT_GE(same_before, 58u);  // 3 s at 20 Hz, the first may fall before the start
  ASSERT_GT(first_after, 0u);
  const double consistent = DopplerRms(knocked_frames, knocked_rows, first_after);
  const double unknocked_velocity = DopplerRms(knocked_frames, plain_rows, first_after);
  EXPECT_LT(consistent, 0.03);
  EXPECT_GT(unknocked_velocity, 3.0 * consistent);
}

TEST_F(SimulateCommand, KnockOptionErrorsExitWithTwoAndNameTheProblem) {
  const std::string common =
      "simulate --profile agile --seed 1 --duration 5 --out " + dir_.string();
  std::string output;
  EXPECT_EQ(RunRadcal(common + " --knock-deg 3", &output), 2);
  EXPECT_NE(output.find("--knock-deg and --knock-m need --knock-at"), std::string::npos) << output;
  EXPECT_EQ(RunRadcal(common + " --knock-at 5", &output), 2);
  EXPECT_NE(output.find("knock.at_s must lie inside the duration"), std::string::npos) << output;
  EXPECT_EQ(RunRadcal(common + " --knock-at 0", &output), 2);
  EXPECT_NE(output.find("knock.at_s must be finite and > 0"), std::string::npos) << output;
  EXPECT_EQ(RunRadcal(common + " --knock-at 2 --knock-deg -1", &output), 2);
  EXPECT_NE(output.find("--knock-deg must be in [0, 180]"), std::string::npos) << output;
  EXPECT_FALSE(fs::exists(dir_));
}

TEST_F(SimulateCommand, UnwritableOutputExitsWithOneAndLeavesNoTruth) {
  // A regular file where the folder should be: the command cannot create its output.
  fs::create_directories(dir_);
  std::ofstream(dir_ / "blocker") << "x";
  std::string output;
  EXPECT_EQ(RunRadcal("simulate --profile agile --seed 1 --duration 2 --out " +
                          (dir_ / "blocker" / "out").string(),
                      &output),
            1);
  EXPECT_NE(output.find("cannot create folder"), std::string::npos) << output;
  EXPECT_FALSE(fs::exists(dir_ / "blocker" / "out" / "truth.json"));
}

}  // namespace
}  // namespace radcal
