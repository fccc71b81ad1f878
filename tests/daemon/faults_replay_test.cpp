// radcald against damaged inputs: a radar that goes silent for 30 s, garbage in the candump log,
// camera poses that jump back or forward in time, NaN poses. Each fault is cut into a copy of one
// clean 4-minute handheld recording; the daemon must count and log what it skips, run to the end
// of the replay and still commit a calibration within the targets, with no drift where the
// mounting never moved. It runs in this process, so that its counters and its log can be read.
// Last, two replays at speed max of a damaged recording write the same history, byte for byte.
#include <gtest/gtest.h>
#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>

#include <cstdio>
#include <sstream>

#include "in_process_replay.hpp"
#include "radcal/daemon/daemon.hpp"
#include "replay_support.hpp"
#include "temp_folder.hpp"
#include "whole_files.hpp"

namespace radcal::testing {
namespace {

using daemon::Daemon;

// Where the faults sit in the recording, from its first stamp [s].
constexpr double kRadarSilenceBeginS = 100.0;
constexpr double kRadarSilenceS = 30.0;

class FaultsLongReplay : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    folder_ = new TempFolder();
    const RunResult simulated =
        Simulate({"--profile", "handheld", "--seed", "5", "--duration", "240"}, Clean());
    ASSERT_EQ(simulated.exit_code, 0) << simulated.output;
  }
  static void TearDownTestSuite() { delete folder_; }

  void SetUp() override {
    log_ = std::make_shared<std::ostringstream>();
    auto sink = std::make_shared<spdlog::sinks::ostream_sink_mt>(*log_);
    previous_logger_ = spdlog::default_logger();
    spdlog::set_default_logger(std::make_shared<spdlog::logger>("radcald", sink));
  }
  void TearDown() override { spdlog::set_default_logger(previous_logger_); }

  static std::filesystem::path Clean() { return folder_->path() / "clean"; }
  static std::filesystem::path CleanRadar() { return Clean() / "radar_canfd.log"; }
  static std::filesystem::path CleanCamera() { return Clean() / "camera_tum.txt"; }
  static double BeginS() { return FirstTumStamp(CleanCamera()); }

  /// Replays in this process with the default configuration; the daemon after the end.
  std::unique_ptr<Daemon> RunDaemon(const std::filesystem::path& radar,
                                    const std::filesystem::path& camera, const std::string& name) {
    state_dir_ = folder_->path() / ("state_" + name);
    return ReplayInProcess(daemon::DaemonConfig{}, radar, camera, state_dir_);
  }

  /// The calibration stayed right: calibrated within the targets of the truth, never drifted.
  void ExpectCalibrationRight() const {
    const std::vector<nlohmann::json> history =
        ReadHistory(state_dir_ / "radar0" / "history.jsonl");
    EXPECT_FALSE(EventsNamed(history, "calibration_accepted").empty()) << log_->str();
    for (const char* event : {"drift_suspected", "drift_confirmed", "rollback"}) {
      EXPECT_TRUE(EventsNamed(history, event).empty()) << event << "\n" << log_->str();
    }
    const nlohmann::json active = ReadJson(state_dir_ / "radar0" / "active.json");
    EXPECT_EQ(active.at("state"), "calibrated");
    const CalibrationError error = ErrorOf(active, TruthOf(ReadJson(Clean() / "truth.json")));
    EXPECT_TRUE(error.WithinTargets()) << error.Describe();
  }

  std::string Log() const { return log_->str(); }

  static inline TempFolder* folder_ = nullptr;
  std::shared_ptr<std::ostringstream> log_;
  std::shared_ptr<spdlog::logger> previous_logger_;
  std::filesystem::path state_dir_;
};

// The lines of a text file, each with its newline.
std::vector<std::string> Lines(const std::filesystem::path& path) {
  std::vector<std::string> lines;
  std::istringstream in(ReadWholeFile(path));
  for (std::string line; std::getline(in, line);) lines.push_back(line + "\n");
  return lines;
}

std::string Join(const std::vector<std::string>& lines) {
  std::string text;
  for (const std::string& line : lines) text += line;
  return text;
}

// The stamp of a candump line "(1700000000.000400) can0 ...".
double CandumpStamp(const std::string& line) {
  return std::stod(line.substr(1));
}

// The stamp of a TUM pose line; nullopt for comments.
std::optional<double> TumStamp(const std::string& line) {
  if (line.empty() || line[0] == '#') return std::nullopt;
  return std::stod(line);
}

TEST_F(FaultsLongReplay, RadarSilentForThirtySecondsThenBack) {
  const double begin = BeginS();
  std::vector<std::string> kept;
  std::size_t cut = 0;
  for (const std::string& line : Lines(CleanRadar())) {
    const double t = CandumpStamp(line) - begin;
    if (t >= kRadarSilenceBeginS && t < kRadarSilenceBeginS + kRadarSilenceS) {
      ++cut;
      continue;
    }
    kept.push_back(line);
  }
  ASSERT_GT(cut, 1000u);
  const std::filesystem::path radar = folder_->path() / "silent.log";
  WriteWholeFile(radar, Join(kept));

  const std::unique_ptr<Daemon> daemon = RunDaemon(radar, CleanCamera(), "silent");
  ASSERT_NE(daemon, nullptr);
  ExpectCalibrationRight();
  // The windows that held the silence were not taken for calibrations: the frames after it came
  // back and the daemon calibrated on them (an accepted window ends after the silence).
  const std::vector<nlohmann::json> accepted =
      EventsNamed(ReadHistory(state_dir_ / "radar0" / "history.jsonl"), "calibration_accepted");
  ASSERT_FALSE(accepted.empty());
  EXPECT_GT(accepted.back().at("time_s").get<double>() - begin,
            kRadarSilenceBeginS + kRadarSilenceS);
  // The silence is logged when it begins and when it ends, and counted once.
  EXPECT_NE(Log().find("radar0 radar: nothing for"), std::string::npos) << Log();
  EXPECT_NE(Log().find("radar0 radar: data again after 3"), std::string::npos) << Log();
  ASSERT_EQ(daemon->CurrentStatus().radars.size(), 1u);
  EXPECT_EQ(daemon->CurrentStatus().radars[0].silences, 1u);
  EXPECT_EQ(daemon->CurrentStatus().camera_silences, 0u);
}

TEST_F(FaultsLongReplay, GarbageLinesInTheCandumpAreCountedAndLogged) {
  std::vector<std::string> lines = Lines(CleanRadar());
  // Damaged records: each opens like one, with '(' (a line that does not is a comment to
  // canplayer and to the reader, counted as such).
  const std::vector<std::string> garbage = {
      "(1700000000.5) can0\n",
      "(abc) can0 0A1##0\n",
      "(1700000001.000000) can0 ZZZ##1zz\n",
      "(\x01\x02\xff\xfe garbage bytes\n",
      "(1700000002.000000)\n",
  };
  std::vector<std::string> damaged;
  std::size_t inserted = 0;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (i > 0 && i % 10000 == 0) {
      damaged.push_back(garbage[inserted % garbage.size()]);
      ++inserted;
    }
    if (i == 5000) damaged.push_back("a line that is no record\n");
    damaged.push_back(lines[i]);
  }
  ASSERT_GE(inserted, 8u);
  const std::filesystem::path radar = folder_->path() / "garbage.log";
  WriteWholeFile(radar, Join(damaged));

  const std::unique_ptr<Daemon> daemon = RunDaemon(radar, CleanCamera(), "garbage");
  ASSERT_NE(daemon, nullptr);
  EXPECT_NE(Log().find("radar replay: " + std::to_string(inserted) + " bad records"),
            std::string::npos)
      << Log();
  ExpectCalibrationRight();
}

TEST_F(FaultsLongReplay, CameraPosesJumpingBackAndForwardInTimeAreCountedAndLogged) {
  std::vector<std::string> lines = Lines(CleanCamera());
  const double begin = BeginS();
  std::vector<std::string> damaged;
  bool jumped_back = false;
  bool jumped_forward = false;
  double forward_stamp = 0.0;
  std::size_t skipped_after_forward = 0;
  char stamped[512];
  for (const std::string& line : lines) {
    const std::optional<double> t = TumStamp(line);
    if (t && jumped_forward && *t <= forward_stamp) ++skipped_after_forward;
    damaged.push_back(line);
    if (!t) continue;
    const std::string pose = line.substr(line.find(' '));
    if (!jumped_back && *t - begin > 70.0) {
      // A pose 10 s in the past.
      std::snprintf(stamped, sizeof(stamped), "%.9f", *t - 10.0);
      damaged.push_back(stamped + pose);
      jumped_back = true;
    } else if (!jumped_forward && *t - begin > 150.0) {
      // A pose 2 s in the future (between two frame instants): the poses up to then come behind
      // it and are refused too.
      forward_stamp = *t + 2.0 + 1.0 / 60.0;
      std::snprintf(stamped, sizeof(stamped), "%.9f", forward_stamp);
      damaged.push_back(stamped + pose);
      jumped_forward = true;
    }
  }
  ASSERT_TRUE(jumped_back && jumped_forward);
  ASSERT_GT(skipped_after_forward, 50u);
  const std::filesystem::path camera = folder_->path() / "jumps.txt";
  WriteWholeFile(camera, Join(damaged));

  const std::unique_ptr<Daemon> daemon = RunDaemon(CleanRadar(), camera, "jumps");
  ASSERT_NE(daemon, nullptr);
  EXPECT_EQ(CameraBadLines(*daemon), 1 + skipped_after_forward);
  EXPECT_NE(Log().find("camera replay: skipped"), std::string::npos) << Log();
  ExpectCalibrationRight();
}

TEST_F(FaultsLongReplay, NanPosesAreCountedAndLogged) {
  std::vector<std::string> lines = Lines(CleanCamera());
  std::size_t poisoned = 0;
  for (std::size_t i = 100; i < lines.size(); i += 97) {
    const std::optional<double> t = TumStamp(lines[i]);
    if (!t) continue;
    const std::string stamp = lines[i].substr(0, lines[i].find(' '));
    lines[i] = stamp + (poisoned % 2 == 0 ? " nan 0 0 0 0 0 1\n" : " 1 2 3 0 nan 0 1\n");
    ++poisoned;
  }
  ASSERT_GE(poisoned, 50u);
  const std::filesystem::path camera = folder_->path() / "nan.txt";
  WriteWholeFile(camera, Join(lines));

  const std::unique_ptr<Daemon> daemon = RunDaemon(CleanRadar(), camera, "nan");
  ASSERT_NE(daemon, nullptr);
  EXPECT_EQ(CameraBadLines(*daemon), poisoned);
  EXPECT_NE(Log().find("camera replay: skipped"), std::string::npos) << Log();
  EXPECT_NE(Log().find("expected a finite number"), std::string::npos) << Log();
  ExpectCalibrationRight();
}

TEST_F(FaultsLongReplay, TwoReplaysAtMaxSpeedWriteTheSameHistory) {
  // A damaged recording (garbage lines and a radar silence), so that the skipping is part of
  // what must be deterministic.
  const double begin = BeginS();
  std::vector<std::string> damaged;
  std::size_t index = 0;
  for (const std::string& line : Lines(CleanRadar())) {
    const double t = CandumpStamp(line) - begin;
    if (t >= kRadarSilenceBeginS && t < kRadarSilenceBeginS + kRadarSilenceS) continue;
    if (++index % 25000 == 0) damaged.push_back("garbage\n");
    damaged.push_back(line);
  }
  const std::filesystem::path radar = folder_->path() / "damaged.log";
  WriteWholeFile(radar, Join(damaged));

  std::vector<std::string> histories;
  for (const char* run : {"first", "second"}) {
    const std::filesystem::path state_dir =
        folder_->path() / ("state_deterministic_" + std::string(run));
    const RunResult replayed = Replay(radar, CleanCamera(), state_dir, {"--speed", "max"});
    ASSERT_EQ(replayed.exit_code, 0) << replayed.output;
    histories.push_back(ReadWholeFile(state_dir / "radar0" / "history.jsonl"));
  }
  EXPECT_FALSE(histories[0].empty());
  EXPECT_EQ(histories[0], histories[1]);
}

}  // namespace
}  // namespace radcal::testing
