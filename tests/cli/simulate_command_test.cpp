// End-to-end tests of `radcal simulate`: the real executable, its files, its exit codes.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <Eigen/Core>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "radcal/io/radar_csv.hpp"
#include "radcal/io/tum_poses.hpp"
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
