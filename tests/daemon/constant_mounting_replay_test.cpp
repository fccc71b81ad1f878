// radcald end to end on half an hour of handheld motion with a mounting that never moves: thirty
// windows compared with the active calibration, and not one may look like drift (the floors and
// the chi-square test with k = 2 exist for exactly this). Several seeds, so that one lucky
// trajectory does not pass for the rule.
#include <gtest/gtest.h>

#include "replay_support.hpp"
#include "temp_folder.hpp"

namespace radcal::testing {
namespace {

class ConstantMountingLongReplay : public ::testing::TestWithParam<int> {
 protected:
  static void SetUpTestSuite() { folder_ = new TempFolder(); }
  static void TearDownTestSuite() { delete folder_; }

  static inline TempFolder* folder_ = nullptr;
};

TEST_P(ConstantMountingLongReplay, ThirtyMinutesWithoutAnyDriftSuspected) {
  const std::string seed = std::to_string(GetParam());
  const std::filesystem::path recording = folder_->path() / ("seed" + seed);
  const RunResult simulated =
      Simulate({"--profile", "handheld", "--seed", seed, "--duration", "1800"}, recording);
  ASSERT_EQ(simulated.exit_code, 0) << simulated.output;
  const std::filesystem::path state_dir = folder_->path() / ("state" + seed);
  const RunResult replayed =
      Replay(recording / "radar_canfd.log", recording / "camera_tum.txt", state_dir);
  ASSERT_EQ(replayed.exit_code, 0) << replayed.output;

  const std::vector<nlohmann::json> history = ReadHistory(state_dir / "radar0" / "history.jsonl");
  // The half hour was calibrated window after window (one per cooldown of 60 s), so the drift
  // test had its chances.
  const std::vector<nlohmann::json> accepted = EventsNamed(history, "calibration_accepted");
  EXPECT_GE(accepted.size(), 20u) << replayed.output;
  for (const char* event : {"drift_suspected", "drift_confirmed", "rollback"}) {
    EXPECT_TRUE(EventsNamed(history, event).empty()) << event << "\n" << replayed.output;
  }
  EXPECT_EQ(EventsNamed(history, "calibration_adopted").size(), 1u) << replayed.output;

  const nlohmann::json active = ReadJson(state_dir / "radar0" / "active.json");
  EXPECT_EQ(active.at("state"), "calibrated");
  const CalibrationError error = ErrorOf(active, TruthOf(ReadJson(recording / "truth.json")));
  EXPECT_TRUE(error.WithinTargets()) << error.Describe();
}

INSTANTIATE_TEST_SUITE_P(Seeds, ConstantMountingLongReplay, ::testing::Values(11, 12));

}  // namespace
}  // namespace radcal::testing
