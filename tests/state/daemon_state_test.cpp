#include "radcal/state/daemon_state.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace radcal::state {
namespace {

TEST(DaemonState, NamesRoundTripAndUnknownNamesAreRefused) {
  for (const DaemonState state : {DaemonState::kUncalibrated, DaemonState::kCalibrated,
                                  DaemonState::kSuspect, DaemonState::kDrifted}) {
    EXPECT_EQ(DaemonStateFromString(ToString(state)), state);
  }
  EXPECT_EQ(ToString(DaemonState::kDrifted), "drifted");
  EXPECT_EQ(DaemonStateFromString("Calibrated"), std::nullopt);
  EXPECT_EQ(DaemonStateFromString(""), std::nullopt);
}

TEST(HistoryEvent, NamesRoundTripAndUnknownNamesAreRefused) {
  for (const HistoryEvent event :
       {HistoryEvent::kCalibrationAccepted, HistoryEvent::kCalibrationRejected,
        HistoryEvent::kDriftSuspected, HistoryEvent::kDriftConfirmed,
        HistoryEvent::kCalibrationAdopted, HistoryEvent::kRollback}) {
    EXPECT_EQ(HistoryEventFromString(ToString(event)), event);
  }
  EXPECT_EQ(ToString(HistoryEvent::kCalibrationAdopted), "calibration_adopted");
  EXPECT_EQ(HistoryEventFromString("drift"), std::nullopt);
}

TEST(IsValidRadarName, AcceptsTheConfigurationRuleOnly) {
  for (const std::string& name : std::vector<std::string>{"front", "radar0", "rear_left", "a-b",
                                                          "0", std::string(255, 'x')}) {
    EXPECT_TRUE(IsValidRadarName(name)) << name;
  }
  for (const std::string& name : std::vector<std::string>{
           "", ".", "..", ".hidden", "Front", "a/b", "a b", "a.b", "a\\b", std::string(256, 'x')}) {
    EXPECT_FALSE(IsValidRadarName(name)) << name;
  }
}

}  // namespace
}  // namespace radcal::state
