// The control socket of a running radcald: a real Daemon replaying a short simulated recording
// at its recorded pace, its socket in a temporary runtime folder, and the real `radcal` tool.
// What a command changes must reach the supervisor, and approve and rollback must leave their
// events in the state directory exactly as a solve's events do.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <memory>
#include <numbers>
#include <string>
#include <thread>

#include "control_client.hpp"
#include "radcal/daemon/daemon.hpp"
#include "radcal/daemon/runtime_options.hpp"
#include "radcal/daemon/state_mapping.hpp"
#include "radcal/geometry/so3.hpp"
#include "radcal/io/radar_csv.hpp"
#include "radcal/io/tum_poses.hpp"
#include "radcal/sim/scenario.hpp"
#include "radcal/state/state_store.hpp"
#include "temp_folder.hpp"

namespace radcal::daemon {
namespace {

using nlohmann::json;

constexpr double kDegPerRad = 180.0 / std::numbers::pi;

online::CalibrationEstimate Estimate(const Eigen::Vector3d& rotation_vector_rad,
                                     const Eigen::Vector3d& t_m, double end_s) {
  online::CalibrationEstimate estimate;
  estimate.T_cr.R = geometry::ExpSO3<double>(rotation_vector_rad);
  estimate.T_cr.t = t_m;
  estimate.time_offset_s = 0.004;
  estimate.covariance = online::TangentMatrix::Identity() * 1e-6;
  estimate.window_begin = Timestamp::FromSeconds(end_s - 60.0);
  estimate.window_end = Timestamp::FromSeconds(end_s);
  return estimate;
}

// Runs `radcal <args>` and returns its standard output (and its exit code in *exit_code).
std::string RunRadcal(const std::string& args, int* exit_code) {
  const std::string command = std::string(RADCAL_CLI_PATH) + " " + args + " 2>&1";
  FILE* pipe = ::popen(command.c_str(), "r");
  std::string output;
  char buffer[4096];
  std::size_t n;
  while ((n = std::fread(buffer, 1, sizeof(buffer), pipe)) > 0) output.append(buffer, n);
  const int status = ::pclose(pipe);
  *exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return output;
}

class ControlDaemon : public ::testing::Test {
 protected:
  // The active calibration A and, drifted away from it by 2 deg and 5 cm, the candidate C.
  const Eigen::Vector3d rotation_a_{0.01, -1.2, 0.02};
  const Eigen::Vector3d rotation_c_{0.01, -1.2 + 2.0 / kDegPerRad, 0.02};
  const Eigen::Vector3d t_a_{0.10, 0.02, -0.05};
  const Eigen::Vector3d t_c_{0.15, 0.02, -0.05};

  void SetUp() override {
    sim::ScenarioOptions options =
        sim::ScenarioOptions::ForProfile(sim::TrajectoryProfile::kHandheld, 5);
    options.duration_s = 90.0;
    const sim::Scenario scenario = sim::GenerateScenario(options);
    ASSERT_TRUE(io::WriteRadarCsv(folder_.path() / "radar.csv", scenario.radar_frames).ok());
    ASSERT_TRUE(io::WriteTumPoses(folder_.path() / "camera.txt", scenario.camera_poses).ok());
    config_.daemon.state_dir = (folder_.path() / "state").string();
    config_.daemon.runtime_dir = (folder_.path() / "run").string();
    config_.drift.policy = DriftPolicy::kHold;
    socket_ = folder_.path() / "run" / "control.sock";
  }

  // Stores radar0 as a daemon under the hold policy leaves it after a confirmed drift: A active,
  // C waiting for approval.
  void StoreDrifted() {
    Result<RadarChannelOptions> channel = ChannelOptionsOf(config_, config_.radars[0]);
    ASSERT_TRUE(channel.ok()) << channel.error().ToString();
    online::CalibrationSupervisor supervisor(channel->supervisor);
    ASSERT_TRUE(supervisor
                    .Restore(Estimate(rotation_a_, t_a_, 100.0), online::SupervisorState::kDrifted,
                             Estimate(rotation_c_, t_c_, 200.0))
                    .ok());
    Result<state::StateStore> store = state::StateStore::Open(config_.daemon.state_dir);
    ASSERT_TRUE(store.ok()) << store.error().ToString();
    ASSERT_TRUE(
        store->WriteActive("radar0", ActiveCalibrationOf(supervisor, Timestamp::FromSeconds(200)))
            .ok());
  }

  // Starts the daemon on its own thread and waits until its socket answers.
  void StartDaemon() {
    ReplayInputs replay;
    replay.radar_files = {folder_.path() / "radar.csv"};
    replay.camera_poses = folder_.path() / "camera.txt";
    replay.speed = 1.0;  // at the recorded pace: the replay lasts while the test talks to it
    replay.control_socket = true;
    Result<std::unique_ptr<Daemon>> daemon = Daemon::Create(config_, replay);
    ASSERT_TRUE(daemon.ok()) << daemon.error().ToString();
    daemon_ = std::move(*daemon);
    runner_ = std::thread([this] { run_status_ = daemon_->Run(); });
    for (int attempt = 0; attempt < 1000; ++attempt) {
      if (control::Request(socket_, json{{"command", "status"}}).ok()) return;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    FAIL() << "the control socket never answered";
  }

  void StopDaemon() {
    if (!daemon_) return;
    daemon_->Stop();
    runner_.join();
    EXPECT_TRUE(run_status_.ok()) << run_status_.error().ToString();
    EXPECT_FALSE(std::filesystem::exists(socket_)) << "the socket is removed at the end";
  }

  void TearDown() override {
    if (runner_.joinable()) StopDaemon();
  }

  json Ask(json request) {
    Result<json> reply = control::Request(socket_, request);
    EXPECT_TRUE(reply.ok()) << reply.error().ToString();
    return reply.ok() ? *reply : json::object();
  }

  static Eigen::Vector3d RotationVectorRad(const json& radar) {
    const json& r = radar["active"]["rotation_vector_deg"];
    return Eigen::Vector3d(r[0].get<double>(), r[1].get<double>(), r[2].get<double>()) / kDegPerRad;
  }

  testing::TempFolder folder_;
  DaemonConfig config_;
  std::filesystem::path socket_;
  std::unique_ptr<Daemon> daemon_;
  std::thread runner_;
  Status run_status_ = Status::Ok();
};

TEST_F(ControlDaemon, StatusReportsTheResumedStateWithTheActiveCalibrationAndCounters) {
  StoreDrifted();
  StartDaemon();
  const json status = Ask({{"command", "status"}});
  ASSERT_EQ(status["ok"], true) << status.dump();
  ASSERT_EQ(status["radars"].size(), 1u);
  const json& radar = status["radars"][0];
  EXPECT_EQ(radar["name"], "radar0");
  EXPECT_EQ(radar["state"], "drifted");
  EXPECT_EQ(radar["paused"], false);
  EXPECT_LT((RotationVectorRad(radar) - rotation_a_).norm(), 1e-9);
  EXPECT_NEAR(radar["active"]["translation_m"][0].get<double>(), t_a_.x(), 1e-12);
  EXPECT_NEAR(radar["active"]["time_offset_s"].get<double>(), 0.004, 1e-12);
  // 3 sigma of a 1e-6 variance: 3 mm, and 3 mrad in degrees.
  EXPECT_NEAR(radar["active"]["translation_3sigma_m"][1].get<double>(), 0.003, 1e-9);
  EXPECT_NEAR(radar["active"]["rotation_3sigma_deg"][2].get<double>(), 0.003 * kDegPerRad, 1e-9);
  for (const char* group : {"rotation", "translation", "time_offset", "scale"}) {
    EXPECT_TRUE(radar["groups"].contains(group)) << group;
  }
  EXPECT_TRUE(radar["counters"].contains("windows_seen"));
  EXPECT_TRUE(radar["counters"]["window"]["radar"].contains("refused_out_of_order"));
  EXPECT_TRUE(radar["counters"]["source"].contains("dropped"));
  EXPECT_TRUE(status["ticks"].is_number());
  EXPECT_TRUE(status["data_time_s"].is_number());

  // Once data has come in, the ages and the monitor's words are there.
  json later;
  for (int attempt = 0; attempt < 500; ++attempt) {
    later = Ask({{"command", "status"}});
    if (later["ticks"].get<int>() >= 2) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_GE(later["ticks"].get<int>(), 2) << later.dump();
  const json& fed = later["radars"][0];
  EXPECT_TRUE(fed["last_radar_frame_age_s"].is_number());
  EXPECT_LT(fed["last_radar_frame_age_s"].get<double>(), 1.0);
  EXPECT_TRUE(later["camera"]["last_pose_age_s"].is_number());
  // Two seconds of data cannot fill the window: the monitor says what is still needed.
  EXPECT_EQ(fed["ready"], false);
  EXPECT_FALSE(fed["motion_needed"].empty());
  EXPECT_GT(fed["counters"]["window"]["radar"]["accepted"].get<int>(), 0);

  // The technician's view of the same state, through the real tool.
  int exit_code = -1;
  const std::string text = RunRadcal("status --socket " + socket_.string(), &exit_code);
  EXPECT_EQ(exit_code, 0) << text;
  for (const char* words : {"radar radar0: drifted", "active calibration (T_cam_radar, +- 3 sigma)",
                            "rotation ", "translation ", "time offset ", "deg +- ",
                            "motion still needed: ", "windows: ", "rejected: none",
                            "last radar frame ", " s ago", "last camera pose ", "camera: "}) {
    EXPECT_NE(text.find(words), std::string::npos) << "missing '" << words << "' in\n" << text;
  }
  EXPECT_NE(text.find(fed["motion_needed"][0].get<std::string>()), std::string::npos) << text;
  const std::string as_json = RunRadcal("status --json --socket " + socket_.string(), &exit_code);
  EXPECT_EQ(exit_code, 0);
  EXPECT_EQ(json::parse(as_json)["radars"][0]["state"], "drifted");
}

TEST_F(ControlDaemon, ApproveAndRollbackReachTheSupervisorAndTheHistory) {
  StoreDrifted();
  StartDaemon();
  int exit_code = -1;
  const std::string approved = RunRadcal("approve --socket " + socket_.string(), &exit_code);
  EXPECT_EQ(exit_code, 0) << approved;
  EXPECT_NE(approved.find("radar0: calibrated; "), std::string::npos) << approved;
  EXPECT_NE(approved.find("calibration_adopted"), std::string::npos) << approved;
  json radar = Ask({{"command", "status"}})["radars"][0];
  EXPECT_EQ(radar["state"], "calibrated");
  EXPECT_LT((RotationVectorRad(radar) - rotation_c_).norm(), 1e-9) << "C is active";

  // Nothing waits for approval any more.
  const std::string again = RunRadcal("approve --socket " + socket_.string(), &exit_code);
  EXPECT_EQ(exit_code, 1);
  EXPECT_NE(again.find("radcald refused: radar0: approve: "), std::string::npos) << again;

  const std::string rolled = RunRadcal("rollback 1 --socket " + socket_.string(), &exit_code);
  EXPECT_EQ(exit_code, 0) << rolled;
  EXPECT_NE(rolled.find("rollback"), std::string::npos) << rolled;
  radar = Ask({{"command", "status"}})["radars"][0];
  EXPECT_LT((RotationVectorRad(radar) - rotation_a_).norm(), 1e-9) << "back to A";

  const json too_far = Ask({{"command", "rollback"}, {"n", 7}});
  EXPECT_EQ(too_far["ok"], false);
  EXPECT_EQ(Ask({{"command", "rollback"}, {"n", -1}})["ok"], false);
  EXPECT_EQ(Ask({{"command", "rollback"}})["ok"], false);
  StopDaemon();

  // The two events, through the daemon's sink: in the history and in active.json.
  Result<state::StateStore> store = state::StateStore::Open(config_.daemon.state_dir);
  ASSERT_TRUE(store.ok());
  Result<state::RadarState> stored = store->LoadRadar("radar0");
  ASSERT_TRUE(stored.ok()) << stored.error().ToString();
  ASSERT_EQ(stored->history.entries.size(), 2u);
  EXPECT_EQ(stored->history.entries[0].event, state::HistoryEvent::kCalibrationAdopted);
  EXPECT_EQ(stored->history.entries[1].event, state::HistoryEvent::kRollback);
  EXPECT_EQ(stored->history.entries[1].state, state::DaemonState::kCalibrated);
  EXPECT_TRUE(stored->history.entries[1].calibration.is_object());
  ASSERT_TRUE(stored->active.has_value());
  EXPECT_EQ(stored->active->state, state::DaemonState::kCalibrated);
  Result<online::CalibrationEstimate> active =
      EstimateFromJson(stored->active->resume.at("active"));
  ASSERT_TRUE(active.ok()) << active.error().ToString();
  EXPECT_LT((geometry::LogSO3<double>(active->T_cr.R) - rotation_a_).norm(), 1e-9);
}

TEST_F(ControlDaemon, RejectKeepsTheActiveCalibrationAndPauseResumeAreShown) {
  StoreDrifted();
  StartDaemon();
  int exit_code = -1;
  const std::string rejected = RunRadcal("reject --socket " + socket_.string(), &exit_code);
  EXPECT_EQ(exit_code, 0) << rejected;
  EXPECT_NE(rejected.find("calibration_rejected"), std::string::npos) << rejected;
  json radar = Ask({{"command", "status"}})["radars"][0];
  EXPECT_EQ(radar["state"], "calibrated");
  EXPECT_LT((RotationVectorRad(radar) - rotation_a_).norm(), 1e-9);
  EXPECT_EQ(Ask({{"command", "approve"}})["ok"], false) << "the candidate is gone";

  EXPECT_EQ(RunRadcal("pause --radar radar0 --socket " + socket_.string(), &exit_code),
            "radar0: calibrated, paused\n");
  EXPECT_EQ(Ask({{"command", "status"}})["radars"][0]["paused"], true);
  EXPECT_EQ(Ask({{"command", "recalibrate"}})["ok"], true);
  EXPECT_EQ(Ask({{"command", "resume"}})["radars"][0]["paused"], false);
  EXPECT_EQ(Ask({{"command", "status"}})["radars"][0]["paused"], false);

  const json unknown_radar = Ask({{"command", "pause"}, {"radar", "rear"}});
  EXPECT_EQ(unknown_radar["ok"], false);
  EXPECT_NE(unknown_radar["error"].get<std::string>().find("unknown radar 'rear'"),
            std::string::npos);
  EXPECT_EQ(Ask({{"command", "explode"}})["ok"], false);
  EXPECT_EQ(Ask({{"radar", "radar0"}})["ok"], false);
  StopDaemon();

  Result<state::StateStore> store = state::StateStore::Open(config_.daemon.state_dir);
  ASSERT_TRUE(store.ok());
  Result<state::RadarState> stored = store->LoadRadar("radar0");
  ASSERT_TRUE(stored.ok());
  ASSERT_EQ(stored->history.entries.size(), 1u) << "pause and resume are no events";
  const state::HistoryEntry& entry = stored->history.entries[0];
  EXPECT_EQ(entry.event, state::HistoryEvent::kCalibrationRejected);
  EXPECT_EQ(entry.state, state::DaemonState::kCalibrated);
  EXPECT_NE(entry.reason.find("rejected by the operator"), std::string::npos) << entry.reason;
  EXPECT_TRUE(entry.calibration.is_object()) << "the discarded candidate";
  ASSERT_TRUE(stored->active.has_value());
  EXPECT_EQ(stored->active->state, state::DaemonState::kCalibrated);
  EXPECT_FALSE(stored->active->resume.contains("candidate"));
}

TEST_F(ControlDaemon, AReplayServesNoSocketUnlessAsked) {
  ReplayInputs replay;
  replay.radar_files = {folder_.path() / "radar.csv"};
  replay.camera_poses = folder_.path() / "camera.txt";
  Result<std::unique_ptr<Daemon>> daemon = Daemon::Create(config_, replay);
  ASSERT_TRUE(daemon.ok()) << daemon.error().ToString();
  (*daemon)->Stop();  // Run opens everything it would serve, then ends at once
  ASSERT_TRUE((*daemon)->Run().ok());
  EXPECT_FALSE(std::filesystem::exists(folder_.path() / "run"));
}

}  // namespace
}  // namespace radcal::daemon
