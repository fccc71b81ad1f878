// End-to-end tests of `radcal calibrate`: simulated recordings through the real executable,
// result.json against the simulator's truth, and every exit code.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>

#include "../support/temp_folder.hpp"
#include "run_radcal.hpp"

namespace radcal {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing_support::ReadAll;
using testing_support::RunRadcal;

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

Eigen::Matrix3d RotationOf(const json& extrinsic) {
  Eigen::Matrix3d R;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) R(i, j) = extrinsic["rotation_matrix"][i][j].get<double>();
  return R;
}

Eigen::Vector3d TranslationOf(const json& extrinsic) {
  return {extrinsic["translation_m"][0].get<double>(), extrinsic["translation_m"][1].get<double>(),
          extrinsic["translation_m"][2].get<double>()};
}

double RotationErrorDeg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  const double cos_angle = std::clamp(((a * b.transpose()).trace() - 1.0) / 2.0, -1.0, 1.0);
  return std::acos(cos_angle) * kRadToDeg;
}

// One simulated recording shared by the tests of a suite (simulating is the slow part).
class CalibrateCommand : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    folder_ = new testing::TempFolder();
    const std::string command =
        "simulate --profile handheld --seed 3 --duration 20 --out " + Recording().string();
    std::string output;
    ASSERT_EQ(RunRadcal(command, &output), 0) << output;
  }
  static void TearDownTestSuite() {
    delete folder_;
    folder_ = nullptr;
  }
  static fs::path Recording() { return folder_->path() / "recording"; }
  static fs::path Path(const std::string& name) { return folder_->path() / name; }
  static json ReadJson(const fs::path& path) { return json::parse(ReadAll(path)); }

  static std::string Inputs(const std::string& radar = "radar_detections.csv") {
    return "--radar " + (Recording() / radar).string() + " --camera-poses " +
           (Recording() / "camera_tum.txt").string();
  }

  static testing::TempFolder* folder_;
};

testing::TempFolder* CalibrateCommand::folder_ = nullptr;

TEST_F(CalibrateCommand, RecoversTheSimulatedTruthAndWritesTheDocumentedFields) {
  std::string output;
  const fs::path result_path = Path("result.json");
  ASSERT_EQ(RunRadcal("calibrate " + Inputs() + " --reference " +
                          (Recording() / "truth.json").string() + " --out " + result_path.string(),
                      &output),
            0)
      << output;
  EXPECT_NE(output.find("difference (estimate - reference)"), std::string::npos) << output;
  EXPECT_NE(output.find("batch: ok"), std::string::npos) << "progress on stderr: " << output;

  const json result = ReadJson(result_path);
  const json truth = ReadJson(Recording() / "truth.json");
  EXPECT_EQ(result["format"], "radcal.calibration");
  EXPECT_EQ(result["status"], "ok");
  const Eigen::Matrix3d R = RotationOf(result["T_cam_radar"]);
  EXPECT_LT((R * R.transpose() - Eigen::Matrix3d::Identity()).norm(), 1e-9);
  // The quaternion says the same as the matrix.
  const json& q = result["T_cam_radar"]["quaternion_wxyz"];
  const Eigen::Quaterniond quaternion(q[0].get<double>(), q[1].get<double>(), q[2].get<double>(),
                                      q[3].get<double>());
  EXPECT_LT(RotationErrorDeg(quaternion.toRotationMatrix(), R), 1e-6);

  EXPECT_LT(RotationErrorDeg(R, RotationOf(truth["T_cam_radar"])), 0.5);
  EXPECT_LT((TranslationOf(result["T_cam_radar"]) - TranslationOf(truth["T_cam_radar"])).norm(),
            0.03);
  EXPECT_NEAR(result["time_offset_s"].get<double>(), truth["time_offset_s"].get<double>(), 0.003);
  EXPECT_NEAR(result["scale"].get<double>() / truth["scale"].get<double>(), 1.0, 0.01);
  // One camera segment: its scale is the scale, with the covariance's stddev.
  ASSERT_EQ(result["segment_scales"].size(), 1u);
  EXPECT_EQ(result["segment_scales"][0]["segment"], 0);
  EXPECT_EQ(result["segment_scales"][0]["scale"], result["scale"]);
  EXPECT_EQ(result["segment_scales"][0]["stddev"], result["stddev"]["scale"]);

  // 8 parameters with scale: a symmetric covariance whose diagonal is the stddev squared.
  ASSERT_EQ(result["covariance"]["parameters"].size(), 8u);
  const json& matrix = result["covariance"]["matrix"];
  ASSERT_EQ(matrix.size(), 8u);
  for (std::size_t i = 0; i < 8; ++i) {
    ASSERT_EQ(matrix[i].size(), 8u);
    for (std::size_t j = 0; j < 8; ++j) {
      EXPECT_DOUBLE_EQ(matrix[i][j].get<double>(), matrix[j][i].get<double>());
    }
  }
  const double sigma_tau = result["stddev"]["time_offset_s"].get<double>();
  EXPECT_NEAR(sigma_tau * sigma_tau, matrix[6][6].get<double>(), 1e-12);
  EXPECT_TRUE(result["identifiability"]["identifiable"].get<bool>());
  EXPECT_EQ(result["initialisation"]["source"], "closed_form");
  EXPECT_GT(result["counts"]["detections_used"].get<int>(), 1000);
  EXPECT_EQ(result["counts"]["camera_poses_used"].get<int>(), 600);
  // The simulator's Doppler noise is 0.05 m/s; its angle noise adds a little at handheld speeds.
  EXPECT_TRUE(result["radar_noise"]["measured"].get<bool>());
  EXPECT_GT(result["radar_noise"]["doppler_sigma_mps"].get<double>(), 0.95 * 0.05);
  EXPECT_LT(result["radar_noise"]["doppler_sigma_mps"].get<double>(), 0.06);
  EXPECT_GT(result["radar_noise"]["residuals_used"].get<int>(), 1000);
  // The simulator's outliers: found by the static-scene check and counted among the rejected.
  EXPECT_TRUE(result["static_scene"]["enabled"].get<bool>());
  EXPECT_NE(result["static_scene"]["message"].get<std::string>().find("removed"),
            std::string::npos);
  EXPECT_GT(result["counts"]["detections_off_static_scene"].get<int>(), 100);
  EXPECT_GE(result["counts"]["detections_rejected"].get<int>(),
            result["counts"]["detections_off_static_scene"].get<int>());
}

// The CAN-FD log holds the same frames as the CSV (the simulator quantises both alike), so the
// calibration through the CAN decoder must give the same answer to the last digit.
TEST_F(CalibrateCommand, TheCanFdLogGivesTheSameAnswerAsTheCsv) {
  ASSERT_EQ(RunRadcal("calibrate --quiet " + Inputs() + " --out " + Path("csv.json").string()), 0);
  std::string output;
  ASSERT_EQ(RunRadcal("calibrate --quiet " + Inputs("radar_canfd.log") + " --out " +
                          Path("can.json").string(),
                      &output),
            0)
      << output;
  const json csv = ReadJson(Path("csv.json"));
  const json can = ReadJson(Path("can.json"));
  EXPECT_EQ(can["inputs"]["radar_format"], "candump");
  EXPECT_EQ(csv["T_cam_radar"], can["T_cam_radar"]);
  EXPECT_EQ(csv["time_offset_s"], can["time_offset_s"]);
}

TEST_F(CalibrateCommand, FromToWindowAndEgoVelocityResidual) {
  std::string output;
  const fs::path out = Path("window.json");
  ASSERT_EQ(RunRadcal("calibrate --quiet " + Inputs() +
                          " --from 2 --to 17 --residual ego-velocity --knot-spacing 0.15 "
                          "--doppler-sigma 0.06 --out " +
                          out.string(),
                      &output),
            0)
      << output;
  const json result = ReadJson(out);
  const double span_s = result["inputs"]["window_end_s"].get<double>() -
                        result["inputs"]["window_begin_s"].get<double>();
  EXPECT_NEAR(span_s, 15.0, 0.05);
  EXPECT_EQ(result["settings"]["radar_residual"], "ego_velocity");
  EXPECT_DOUBLE_EQ(result["settings"]["knot_spacing_s"].get<double>(), 0.15);
  EXPECT_LE(result["counts"]["camera_poses_used"].get<int>(), 452);
  EXPECT_FALSE(result["radar_noise"]["measured"].get<bool>());
  EXPECT_DOUBLE_EQ(result["radar_noise"]["doppler_sigma_mps"].get<double>(), 0.06);
}

TEST_F(CalibrateCommand, TheStaticSceneCheckCanBeSwitchedOff) {
  const fs::path out = Path("no_check.json");
  ASSERT_EQ(
      RunRadcal("calibrate --quiet --no-static-scene-check " + Inputs() + " --out " + out.string()),
      0);
  const json result = ReadJson(out);
  EXPECT_FALSE(result["static_scene"]["enabled"].get<bool>());
  EXPECT_EQ(result["static_scene"]["message"], "");
  EXPECT_EQ(result["counts"]["detections_off_static_scene"], 0);
}

TEST_F(CalibrateCommand, TooShortAWindowFailsWithExitCode4AndNoNumbers) {
  std::string output;
  const fs::path out = Path("short.json");
  EXPECT_EQ(RunRadcal("calibrate --quiet " + Inputs() + " --to 0.4 --out " + out.string(), &output),
            4)
      << output;
  const json result = ReadJson(out);
  EXPECT_EQ(result["status"], "failed");
  EXPECT_FALSE(result["message"].get<std::string>().empty());
  EXPECT_TRUE(result["T_cam_radar"].is_null());
  EXPECT_TRUE(result["time_offset_s"].is_null());
  EXPECT_TRUE(result["covariance"].is_null());
  EXPECT_FALSE(result.contains("unreliable_estimate"));
}

// Leaves a result.json of an earlier run at `path`, to see that a failing run does not keep it.
void WriteStaleResult(const fs::path& path) {
  std::ofstream(path) << R"({"format": "radcal.calibration", "status": "ok"})";
}

TEST_F(CalibrateCommand, UnreadableInputsWriteAFailedResultNamingTheReason) {
  const fs::path out = Path("unreadable.json");
  const std::string camera = " --camera-poses " + (Recording() / "camera_tum.txt").string();
  std::string output;

  WriteStaleResult(out);
  EXPECT_EQ(
      RunRadcal("calibrate --radar /nonexistent.csv" + camera + " --out " + out.string(), &output),
      1);
  EXPECT_NE(output.find("/nonexistent.csv"), std::string::npos) << output;
  json result = ReadJson(out);
  EXPECT_EQ(result["format"], "radcal.calibration");
  EXPECT_EQ(result["status"], "failed");
  EXPECT_NE(result["message"].get<std::string>().find("/nonexistent.csv"), std::string::npos)
      << result["message"];
  EXPECT_TRUE(result["T_cam_radar"].is_null());
  EXPECT_TRUE(result["stddev"].is_null());
  EXPECT_EQ(result["counts"]["radar_frames_total"], 0);
  EXPECT_EQ(result["inputs"]["radar"], "/nonexistent.csv");

  std::ofstream(Path("garbage.txt")) << "not a pose\n";
  WriteStaleResult(out);
  EXPECT_EQ(
      RunRadcal("calibrate --radar " + (Recording() / "radar_detections.csv").string() +
                    " --camera-poses " + Path("garbage.txt").string() + " --out " + out.string(),
                &output),
      1);
  result = ReadJson(out);
  EXPECT_EQ(result["status"], "failed");
  EXPECT_NE(result["message"].get<std::string>().find("garbage.txt"), std::string::npos)
      << result["message"];

  std::ofstream(Path("bad_prior.json")) << "{\"T_cam_radar\": {\"translation_m\": [0, 0]}}";
  WriteStaleResult(out);
  EXPECT_EQ(RunRadcal("calibrate " + Inputs() + " --prior " + Path("bad_prior.json").string() +
                          " --out " + out.string(),
                      &output),
            1);
  EXPECT_NE(output.find("rotation_matrix or quaternion_wxyz"), std::string::npos) << output;
  result = ReadJson(out);
  EXPECT_EQ(result["status"], "failed");
  EXPECT_NE(result["message"].get<std::string>().find("--prior"), std::string::npos)
      << result["message"];
}

TEST_F(CalibrateCommand, UsageErrorsRemoveAnEarlierResultAndWriteNone) {
  const fs::path out = Path("usage.json");
  const std::string out_option = " --out " + out.string();
  std::string output;
  for (const char* arguments :
       {" --residual magic", " --from 5 --to 3", " --knot-spacing 0", " --no-such-option"}) {
    WriteStaleResult(out);
    EXPECT_EQ(RunRadcal("calibrate " + Inputs() + arguments + out_option, &output), 2) << arguments;
    EXPECT_FALSE(fs::exists(out)) << arguments << " left the earlier result";
  }
  EXPECT_EQ(RunRadcal("calibrate " + Inputs(), &output), 2) << "--out is required";

  // --out naming a folder is refused, and the folder stays.
  const fs::path folder = Path("a_folder");
  fs::create_directory(folder);
  EXPECT_EQ(
      RunRadcal("calibrate " + Inputs() + " --residual magic --out " + folder.string(), &output),
      2);
  EXPECT_TRUE(fs::is_directory(folder));

  // --help is no failure: an existing result stays.
  WriteStaleResult(out);
  EXPECT_EQ(RunRadcal("calibrate --help" + out_option, &output), 0);
  EXPECT_TRUE(fs::exists(out));
}

// Planar driving: degenerate without a prior (exit 3, no main numbers); the truth handed back as
// a prior (truth.json has the same T_cam_radar shape as result.json) makes it converge.
TEST(CalibrateCommandVehicle, DegenerateWithoutPriorAndOkWithOne) {
  testing::TempFolder folder;
  const fs::path recording = folder.path() / "recording";
  std::string output;
  ASSERT_EQ(RunRadcal("simulate --profile vehicle --seed 4 --duration 30 --metric --out " +
                          recording.string(),
                      &output),
            0)
      << output;
  const std::string inputs = "calibrate --quiet --metric --radar " +
                             (recording / "radar_detections.csv").string() + " --camera-poses " +
                             (recording / "camera_tum.txt").string();
  const fs::path degenerate_path = folder.path() / "degenerate.json";
  EXPECT_EQ(RunRadcal(inputs + " --out " + degenerate_path.string(), &output), 3) << output;
  const json degenerate = json::parse(ReadAll(degenerate_path));
  EXPECT_EQ(degenerate["status"], "degenerate");
  EXPECT_TRUE(degenerate["T_cam_radar"].is_null());
  EXPECT_TRUE(degenerate.contains("unreliable_estimate"));
  EXPECT_FALSE(degenerate["message"].get<std::string>().empty());

  const fs::path with_prior = folder.path() / "with_prior.json";
  EXPECT_EQ(RunRadcal(inputs + " --prior " + (recording / "truth.json").string() + " --out " +
                          with_prior.string(),
                      &output),
            0)
      << output;
  const json result = json::parse(ReadAll(with_prior));
  EXPECT_EQ(result["status"], "ok");
  EXPECT_TRUE(result["settings"]["prior"].get<bool>());
  // What a car cannot show is named, and its stddev is the prior's (30 deg, 10 cm).
  ASSERT_EQ(result["held_at_prior"].size(), 2u) << result["held_at_prior"].dump();
  EXPECT_EQ(result["held_at_prior"][0].get<std::string>().rfind("rotation about camera", 0), 0u);
  EXPECT_EQ(result["held_at_prior"][1].get<std::string>().rfind("translation along camera", 0), 0u);
  EXPECT_NEAR(result["stddev"]["rotation_deg"][2].get<double>(), 30.0, 1.5);
  EXPECT_NEAR(result["stddev"]["translation_m"][1].get<double>(), 0.1, 0.005);
  EXPECT_TRUE(degenerate["held_at_prior"].empty());
}

}  // namespace
}  // namespace radcal
