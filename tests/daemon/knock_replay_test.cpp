// radcald end to end on the README's main job: an 8-minute simulated handheld recording (TI CAN-FD
// candump log, camera poses of unknown scale) whose radar mounting is knocked by 2 deg and 5 cm
// after 4 minutes, replayed with no initial calibration. The daemon must calibrate within the
// targets of `radcal calibrate` from its first 2 minutes, see the knock within 3 minutes and
// never before it, and end on the knocked mounting.
#include <gtest/gtest.h>

#include "replay_support.hpp"
#include "temp_folder.hpp"

namespace radcal::testing {
namespace {

class KnockLongReplay : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    folder_ = new TempFolder();
    const std::filesystem::path recording = folder_->path() / "knock";
    const RunResult simulated =
        Simulate({"--profile", "handheld", "--seed", "2", "--duration", "480", "--knock-at", "240",
                  "--knock-deg", "2", "--knock-m", "0.05"},
                 recording);
    ASSERT_EQ(simulated.exit_code, 0) << simulated.output;
    state_dir_ = new std::filesystem::path(folder_->path() / "state");
    replayed_ = new RunResult(
        Replay(recording / "radar_canfd.log", recording / "camera_tum.txt", *state_dir_));
    truth_ = new nlohmann::json(ReadJson(recording / "truth.json"));
    data_begin_s_ = FirstTumStamp(recording / "camera_tum.txt");
  }
  static void TearDownTestSuite() {
    delete replayed_;
    delete truth_;
    delete state_dir_;
    delete folder_;
  }

  static inline TempFolder* folder_ = nullptr;
  static inline std::filesystem::path* state_dir_ = nullptr;
  static inline RunResult* replayed_ = nullptr;
  static inline nlohmann::json* truth_ = nullptr;
  static inline double data_begin_s_ = 0.0;
};

TEST_F(KnockLongReplay, CalibratesSeesTheKnockInTimeAndEndsOnTheKnockedMounting) {
  ASSERT_EQ(replayed_->exit_code, 0) << replayed_->output;
  const std::vector<nlohmann::json> history = ReadHistory(*state_dir_ / "radar0" / "history.jsonl");
  ASSERT_FALSE(history.empty()) << replayed_->output;
  const double knock_s = truth_->at("knock").at("at_camera_time_s").get<double>();

  // The first accepted calibration: within 2 minutes of data, within the targets.
  const std::vector<nlohmann::json> accepted = EventsNamed(history, "calibration_accepted");
  ASSERT_FALSE(accepted.empty()) << replayed_->output;
  const nlohmann::json& first = accepted.front();
  EXPECT_LE(first.at("time_s").get<double>() - data_begin_s_, 120.0);
  const CalibrationError first_error = ErrorOf(first.at("calibration"), TruthOf(*truth_));
  EXPECT_TRUE(first_error.WithinTargets()) << first_error.Describe();

  // No drift before the knock (a window that ends before it saw only the first mounting); the
  // drift confirmed within 3 minutes after it.
  for (const char* event : {"drift_suspected", "drift_confirmed"}) {
    for (const nlohmann::json& entry : EventsNamed(history, event)) {
      EXPECT_GT(entry.at("time_s").get<double>(), knock_s) << entry.dump();
    }
  }
  const std::vector<nlohmann::json> confirmed = EventsNamed(history, "drift_confirmed");
  ASSERT_FALSE(confirmed.empty()) << replayed_->output;
  EXPECT_LE(confirmed.front().at("time_s").get<double>() - knock_s, 180.0);

  // Under the default policy (adopt) the daemon ends calibrated on the knocked mounting.
  const nlohmann::json active = ReadJson(*state_dir_ / "radar0" / "active.json");
  EXPECT_EQ(active.at("state"), "calibrated");
  const CalibrationError final_error = ErrorOf(active, TruthOf(*truth_, /*after_knock=*/true));
  EXPECT_TRUE(final_error.WithinTargets()) << final_error.Describe();
  const CalibrationError against_old = ErrorOf(active, TruthOf(*truth_, /*after_knock=*/false));
  EXPECT_GT(against_old.rotation_deg.norm(), 1.0)
      << "the active calibration is not the knocked one";
}

}  // namespace
}  // namespace radcal::testing
