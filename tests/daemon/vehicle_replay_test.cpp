// radcald on a car: a planar figure-eight, the motion that cannot show the whole mounting (only
// yaw, constant height). Without a factory calibration the daemon must never accept one and must
// say which motion is missing; with one (the configuration's radars[].initial, also the prior of
// every solve) it calibrates what the drive shows, holds the rest at the factory value, and tests
// drift only in the directions the windows identified: a factory value that is wrong in a held
// direction (the radar's height) never raises a drift event. The daemon runs in this process so
// that its status (the excitation report) can be read as the control socket would.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "in_process_replay.hpp"
#include "radcal/daemon/config_loader.hpp"
#include "radcal/daemon/daemon.hpp"
#include "radcal/io/tum_poses.hpp"
#include "replay_support.hpp"
#include "temp_folder.hpp"

namespace radcal::testing {
namespace {

using daemon::Daemon;
using daemon::DaemonConfig;

class VehicleLongReplay : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    folder_ = new TempFolder();
    const RunResult simulated =
        Simulate({"--profile", "vehicle", "--seed", "3", "--duration", "300"}, Recording());
    ASSERT_EQ(simulated.exit_code, 0) << simulated.output;
  }
  static void TearDownTestSuite() { delete folder_; }

  static std::filesystem::path Recording() { return folder_->path() / "vehicle"; }

  /// Replays the recording in this process with `config`; the daemon after the end.
  static std::unique_ptr<Daemon> ReplayRecording(DaemonConfig config,
                                                 const std::filesystem::path& state_dir) {
    return ReplayInProcess(std::move(config), Recording() / "radar_canfd.log",
                           Recording() / "camera_tum.txt", state_dir);
  }

  static inline TempFolder* folder_ = nullptr;
};

// The car's vertical in the camera frame: the axis of every turn of a planar drive, from the
// camera poses alone (the poses' world frame is not assumed gravity aligned).
Eigen::Vector3d TurnAxisInCamera(const std::filesystem::path& tum) {
  Result<std::vector<StampedPose>> poses = io::ReadTumPoses(tum);
  EXPECT_TRUE(poses.ok()) << poses.error().ToString();
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  if (!poses.ok()) return sum;
  for (std::size_t i = 0; i + 30 < poses->size(); i += 30) {
    const Eigen::Matrix3d R_a = (*poses)[i].q_world_body.toRotationMatrix();
    const Eigen::Matrix3d R_b = (*poses)[i + 30].q_world_body.toRotationMatrix();
    Eigen::Vector3d axis = geometry::LogSO3(Eigen::Matrix3d(R_a.transpose() * R_b));
    if (sum.dot(axis) < 0) axis = -axis;
    sum += axis;
  }
  return sum.normalized();
}

TEST_F(VehicleLongReplay, WithoutAPriorNothingIsAcceptedAndTheMissingMotionIsNamed) {
  const std::filesystem::path state_dir = folder_->path() / "state_no_prior";
  const std::unique_ptr<Daemon> daemon = ReplayRecording(DaemonConfig{}, state_dir);
  ASSERT_NE(daemon, nullptr);

  const std::vector<nlohmann::json> history = ReadHistory(state_dir / "radar0" / "history.jsonl");
  EXPECT_TRUE(EventsNamed(history, "calibration_accepted").empty());
  EXPECT_TRUE(EventsNamed(history, "calibration_adopted").empty());

  const daemon::EstimatorStatus status = daemon->CurrentStatus();
  ASSERT_EQ(status.radars.size(), 1u);
  const daemon::EstimatorStatus::Radar& radar = status.radars[0];
  EXPECT_EQ(radar.state, online::SupervisorState::kUncalibrated);
  EXPECT_EQ(radar.gate, daemon::SolveGate::kMotion);
  ASSERT_TRUE(radar.excitation.has_value());
  const online::ExcitationReport& report = *radar.excitation;
  // Five minutes of driving are data enough; what is missing is motion: the turns about one axis
  // cannot show the lever arm, and the report says so in a driver's words.
  EXPECT_TRUE(report.enough_data) << report.Describe();
  EXPECT_FALSE(report.ready) << report.Describe();
  const online::GroupExcitation& translation = report.group(online::ParameterGroup::kTranslation);
  EXPECT_FALSE(translation.shown) << report.Describe();
  ASSERT_FALSE(translation.needed.empty()) << report.Describe();
  EXPECT_NE(translation.needed.find("pitch"), std::string::npos) << translation.needed;
  EXPECT_NE(std::find(report.needed.begin(), report.needed.end(), translation.needed),
            report.needed.end())
      << report.Describe();
}

TEST_F(VehicleLongReplay, WithAPriorOnlyTheObservableDirectionsAreCalibratedAndTested) {
  const nlohmann::json truth_json = ReadJson(Recording() / "truth.json");
  const Truth truth = TruthOf(truth_json);
  // The factory value: the true mounting, but 5 cm off along the car's vertical, which a planar
  // drive never shows (more than the 2 cm drift floor).
  const Eigen::Vector3d up_c = TurnAxisInCamera(Recording() / "camera_tum.txt");
  const Eigen::Vector3d factory_t = truth.T_cr.t + 0.05 * up_c;
  const Eigen::Quaterniond q(truth.T_cr.R);
  const std::filesystem::path config_file = folder_->path() / "prior.yaml";
  {
    std::ofstream yaml(config_file);
    yaml.precision(17);
    yaml << "radars:\n"
         << "  - name: radar0\n"
         << "    source: replay\n"
         << "    initial:\n"
         << "      quaternion_wxyz: [" << q.w() << ", " << q.x() << ", " << q.y() << ", " << q.z()
         << "]\n"
         << "      translation_m: [" << factory_t.x() << ", " << factory_t.y() << ", "
         << factory_t.z() << "]\n"
         << "      time_offset_s: 0\n";
  }
  Result<DaemonConfig> config = daemon::LoadDaemonConfig(config_file);
  ASSERT_TRUE(config.ok()) << config.error().ToString();
  const std::filesystem::path state_dir = folder_->path() / "state_prior";
  const std::unique_ptr<Daemon> daemon = ReplayRecording(std::move(*config), state_dir);
  ASSERT_NE(daemon, nullptr);

  const std::vector<nlohmann::json> history = ReadHistory(state_dir / "radar0" / "history.jsonl");
  const std::vector<nlohmann::json> accepted = EventsNamed(history, "calibration_accepted");
  ASSERT_GE(accepted.size(), 3u) << daemon->CurrentStatus().radars[0].excitation->Describe();
  for (const nlohmann::json& entry : accepted) {
    // Every window says what it held at the prior.
    EXPECT_FALSE(entry.at("calibration").at("held_at_prior").empty()) << entry.dump();
  }
  for (const char* event : {"drift_suspected", "drift_confirmed"}) {
    EXPECT_TRUE(EventsNamed(history, event).empty()) << event;
  }

  // What the drive shows is right; the height is the factory's, untouched by the data.
  const nlohmann::json active = ReadJson(state_dir / "radar0" / "active.json");
  EXPECT_EQ(active.at("state"), "calibrated");
  const CalibrationError error = ErrorOf(active, truth);
  const double along_up_m = error.translation_m.dot(up_c);
  const Eigen::Vector3d across_up_m = error.translation_m - along_up_m * up_c;
  EXPECT_NEAR(along_up_m, 0.05, 0.005) << error.Describe();
  EXPECT_LE(across_up_m.norm(), kTranslationTargetM) << error.Describe();
  EXPECT_LE(error.rotation_deg.norm(), kRotationTargetDeg) << error.Describe();
  EXPECT_LE(std::abs(error.time_offset_s), kTimeOffsetTargetS) << error.Describe();
  EXPECT_LE(std::abs(error.scale_relative), kScaleTargetRelative) << error.Describe();
}

}  // namespace
}  // namespace radcal::testing
