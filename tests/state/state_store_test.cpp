#include "radcal/state/state_store.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <set>
#include <string>
#include <vector>

#include "radcal/calib/calibration_json.hpp"
#include "radcal/geometry/so3.hpp"
#include "state_test_support.hpp"

namespace radcal::state {
namespace {

using nlohmann::json;
using testing::CalibrationObject;
using testing::ReadWholeFile;
using testing::TempFolder;
using testing::WriteWholeFile;

StateStore OpenStore(const std::filesystem::path& directory) {
  Result<StateStore> store = StateStore::Open(directory);
  EXPECT_TRUE(store.ok()) << store.error().ToString();
  return std::move(store).value();
}

ActiveCalibration Calibrated(double tau_s, std::int64_t time_ns) {
  ActiveCalibration active;
  active.state = DaemonState::kCalibrated;
  active.time = Timestamp(time_ns);
  active.calibration = CalibrationObject(tau_s);
  active.resume = {{"drift_reference", {{"time_offset_s", tau_s}, {"windows", 3}}},
                   {"fused_covariance", json::array({json::array({1e-6, 0.0}), {0.0, 2e-6}})}};
  return active;
}

unsigned ModeOf(const std::filesystem::path& path) {
  struct stat info {};
  EXPECT_EQ(::stat(path.c_str(), &info), 0) << path;
  return info.st_mode & 07777;
}

TEST(StateStore, OpenCreatesTheMissingDirectoryAndParentsWithMode0750) {
  TempFolder folder;
  const auto directory = folder.path() / "var" / "lib" / "radcald";
  // A strict umask must not narrow the mode.
  const mode_t previous = ::umask(077);
  const Result<StateStore> store = StateStore::Open(directory);
  ::umask(previous);
  ASSERT_TRUE(store.ok()) << store.error().ToString();
  EXPECT_EQ(store->directory(), directory);
  EXPECT_EQ(ModeOf(directory), 0750u);
  EXPECT_EQ(ModeOf(folder.path() / "var"), 0750u);

  ASSERT_TRUE(store->WriteActive("front", Calibrated(0.01, 5)).ok());
  EXPECT_EQ(ModeOf(directory / "front"), 0750u);
  EXPECT_EQ(store->ActivePath("front"), directory / "front" / "active.json");
  EXPECT_EQ(store->HistoryPath("front"), directory / "front" / "history.jsonl");
}

TEST(StateStore, OpenLeavesAnExistingDirectoryAsItIs) {
  TempFolder folder;
  const auto directory = folder.path() / "state";
  std::filesystem::create_directory(directory);
  ::chmod(directory.c_str(), 0700);
  ASSERT_TRUE(StateStore::Open(directory).ok());
  EXPECT_EQ(ModeOf(directory), 0700u);
}

TEST(StateStore, OpenRefusesAFileAndAnEmptyPath) {
  TempFolder folder;
  WriteWholeFile(folder.path() / "file", "x");
  const Result<StateStore> file = StateStore::Open(folder.path() / "file");
  ASSERT_FALSE(file.ok());
  EXPECT_EQ(file.error().code, ErrorCode::kFailedPrecondition);
  EXPECT_EQ(file.error().message.rfind((folder.path() / "file").string() + ": ", 0), 0u);
  const Result<StateStore> below = StateStore::Open(folder.path() / "file" / "state");
  ASSERT_FALSE(below.ok());
  EXPECT_EQ(below.error().code, ErrorCode::kFailedPrecondition);
  const Result<StateStore> empty = StateStore::Open("");
  ASSERT_FALSE(empty.ok());
  EXPECT_EQ(empty.error().code, ErrorCode::kInvalidArgument);
}

TEST(StateStore, AFreshDirectoryHoldsNothing) {
  TempFolder folder;
  const StateStore store = OpenStore(folder.path() / "state");
  const Result<StoredState> stored = store.Load();
  ASSERT_TRUE(stored.ok()) << stored.error().ToString();
  EXPECT_TRUE(stored->radars.empty());
  const Result<RadarState> radar = store.LoadRadar("front");
  ASSERT_TRUE(radar.ok());
  EXPECT_EQ(radar->radar, "front");
  EXPECT_FALSE(radar->active.has_value());
  EXPECT_TRUE(radar->history.entries.empty());
}

TEST(StateStore, ActiveCalibrationRoundTripsExactlyAfterARestart) {
  TempFolder folder;
  const ActiveCalibration written = Calibrated(0.012345678901234567, 1'700'000'000'123'456'789);
  {
    const StateStore store = OpenStore(folder.path() / "state");
    ASSERT_TRUE(store.WriteActive("front", written).ok());
  }
  const StateStore reopened = OpenStore(folder.path() / "state");
  const Result<StoredState> stored = reopened.Load();
  ASSERT_TRUE(stored.ok()) << stored.error().ToString();
  ASSERT_EQ(stored->radars.size(), 1u);
  const RadarState* front = stored->Find("front");
  ASSERT_NE(front, nullptr);
  ASSERT_TRUE(front->active.has_value());
  EXPECT_EQ(*front->active, written);
  EXPECT_EQ(stored->Find("rear"), nullptr);
}

TEST(StateStore, ActiveJsonIsTheResultObjectWithTheDaemonMembersBeside) {
  TempFolder folder;
  const StateStore store = OpenStore(folder.path());
  ASSERT_TRUE(store.WriteActive("front", Calibrated(0.02, 1'700'000'000'000'000'001)).ok());
  const std::string text = ReadWholeFile(store.ActivePath("front"));
  EXPECT_EQ(text.rfind("{\n  \"time_s\": 1700000000.000000001,\n", 0), 0u) << text;
  EXPECT_EQ(text.back(), '\n');
  const json object = json::parse(text);
  EXPECT_EQ(object["format"], "radcal.calibration");
  EXPECT_EQ(object["T_cam_radar"], CalibrationObject(0.02)["T_cam_radar"]);
  EXPECT_EQ(object["state"], "calibrated");
  EXPECT_EQ(object["radar"], "front");
  EXPECT_EQ(object["state_format_version"], 1);
  EXPECT_EQ(object["resume"]["drift_reference"]["windows"], 3);
  EXPECT_EQ(folder.Entries(), (std::set<std::string>{"front"}));
}

TEST(StateStore, ActiveJsonIsAnExtrinsicFileForTheCalibrateTool) {
  TempFolder folder;
  const StateStore store = OpenStore(folder.path());
  geometry::SE3<double> T_cr;
  T_cr.R = geometry::ExpSO3<double>(Eigen::Vector3d(0.1, -1.5, 0.3));
  T_cr.t = Eigen::Vector3d(0.05, -0.12, 0.3);
  ActiveCalibration active = Calibrated(0.0, 0);
  active.calibration["T_cam_radar"] = calib::ExtrinsicJson(T_cr);
  active.calibration["time_offset_s"] = -0.0125;
  active.calibration["scale"] = 2.5;
  ASSERT_TRUE(store.WriteActive("front", active).ok());

  const Result<calib::ExtrinsicFile> file = calib::ReadExtrinsicFile(store.ActivePath("front"));
  ASSERT_TRUE(file.ok()) << file.error().ToString();
  EXPECT_LT((file->T_cr.R - T_cr.R).norm(), 1e-12);
  EXPECT_EQ(file->T_cr.t, T_cr.t);
  EXPECT_EQ(file->time_offset_s, -0.0125);
  EXPECT_EQ(file->scale, 2.5);
}

TEST(StateStore, UncalibratedNeedsNoCalibration) {
  TempFolder folder;
  const StateStore store = OpenStore(folder.path());
  ActiveCalibration active;
  active.time = Timestamp(-42);
  ASSERT_TRUE(store.WriteActive("rear_left", active).ok());
  const Result<RadarState> read = store.LoadRadar("rear_left");
  ASSERT_TRUE(read.ok()) << read.error().ToString();
  ASSERT_TRUE(read->active.has_value());
  EXPECT_EQ(*read->active, active);
  EXPECT_TRUE(read->active->calibration.is_null());
  EXPECT_TRUE(read->active->resume.is_null());
}

TEST(StateStore, RewritingReplacesTheFileAndLeavesNoTemporary) {
  TempFolder folder;
  const StateStore store = OpenStore(folder.path());
  for (int i = 0; i < 5; ++i) {
    ASSERT_TRUE(store.WriteActive("front", Calibrated(0.001 * i, i)).ok());
  }
  const Result<RadarState> read = store.LoadRadar("front");
  ASSERT_TRUE(read.ok());
  EXPECT_EQ(*read->active, Calibrated(0.004, 4));
  std::set<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator(store.RadarDirectory("front"))) {
    names.insert(entry.path().filename().string());
  }
  EXPECT_EQ(names, (std::set<std::string>{"active.json"}));
}

TEST(StateStore, WriteActiveRefusesWhatItCouldNotReadBack) {
  TempFolder folder;
  const StateStore store = OpenStore(folder.path());
  for (const std::string& name :
       std::vector<std::string>{"", "Front", "..", ".", "a/b", "front ", std::string(256, 'a')}) {
    const Status status = store.WriteActive(name, Calibrated(0.0, 0));
    ASSERT_FALSE(status.ok()) << name;
    EXPECT_EQ(status.error().code, ErrorCode::kInvalidArgument);
  }
  EXPECT_TRUE(store.WriteActive(std::string(255, 'a'), Calibrated(0.0, 0)).ok());

  ActiveCalibration no_calibration = Calibrated(0.0, 0);
  no_calibration.calibration = nullptr;
  for (const DaemonState state :
       {DaemonState::kCalibrated, DaemonState::kSuspect, DaemonState::kDrifted}) {
    no_calibration.state = state;
    EXPECT_FALSE(store.WriteActive("front", no_calibration).ok());
  }
  for (const char* key : {"state", "radar", "time_s", "resume", "state_format_version"}) {
    ActiveCalibration clash = Calibrated(0.0, 0);
    clash.calibration[key] = 1;
    const Status status = store.WriteActive("front", clash);
    ASSERT_FALSE(status.ok()) << key;
    EXPECT_NE(status.error().message.find(key), std::string::npos);
  }
  ActiveCalibration not_object = Calibrated(0.0, 0);
  not_object.calibration = json::array({1});
  EXPECT_FALSE(store.WriteActive("front", not_object).ok());
  not_object.calibration = json::object();
  EXPECT_FALSE(store.WriteActive("front", not_object).ok());
  EXPECT_FALSE(std::filesystem::exists(store.RadarDirectory("front")));
}

TEST(StateStore, DamagedActiveFilesAreErrorsThatNameThePath) {
  TempFolder folder;
  const StateStore store = OpenStore(folder.path());
  ASSERT_TRUE(store.WriteActive("front", Calibrated(0.0, 0)).ok());
  const std::string good = ReadWholeFile(store.ActivePath("front"));
  const auto replaced = [&good](const std::string& from, const std::string& to) {
    std::string text = good;
    const std::size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return text.replace(at, from.size(), to);
  };
  const std::vector<std::pair<std::string, std::string>> damaged = {
      {good.substr(0, good.size() / 2), "not JSON"},
      {"[1]\n", "not a JSON object"},
      {replaced("\"state_format_version\": 1", "\"state_format_version\": 2"),
       "state_format_version 2 is not supported"},
      {replaced("\"state_format_version\": 1", "\"state_format_version_\": 1"),
       "no state_format_version"},
      {replaced("\"radar\": \"front\"", "\"radar\": \"rear\""), "the file is radar 'rear'"},
      {replaced("\"state\": \"calibrated\"", "\"state\": \"fine\""), "unknown state 'fine'"},
      {replaced("\"time_s\": 0.000000000", "\"time_s\": 0.0000000001"), "time_s: "},
      {replaced("\"time_s\": 0.000000000", "\"time_s\": 0e0"), "time_s: "},
      {R"({"state_format_version": 1, "radar": "front", "state": "drifted", "time_s": 1})",
       "state drifted without a calibration"},
  };
  for (const auto& [text, what] : damaged) {
    WriteWholeFile(store.ActivePath("front"), text);
    const Result<RadarState> read = store.LoadRadar("front");
    ASSERT_FALSE(read.ok()) << what;
    EXPECT_EQ(read.error().code, ErrorCode::kParseError);
    EXPECT_EQ(read.error().message.rfind(store.ActivePath("front").string() + ": " + what, 0), 0u)
        << read.error().message;
    EXPECT_FALSE(store.Load().ok());
  }
}

TEST(StateStore, HistoryRoundTripsThroughTheStore) {
  TempFolder folder;
  std::vector<HistoryEntry> written;
  {
    const StateStore store = OpenStore(folder.path());
    const std::vector<std::pair<HistoryEvent, DaemonState>> steps = {
        {HistoryEvent::kCalibrationRejected, DaemonState::kUncalibrated},
        {HistoryEvent::kCalibrationAccepted, DaemonState::kUncalibrated},
        {HistoryEvent::kCalibrationAdopted, DaemonState::kCalibrated},
        {HistoryEvent::kDriftSuspected, DaemonState::kSuspect},
        {HistoryEvent::kDriftConfirmed, DaemonState::kDrifted},
        {HistoryEvent::kRollback, DaemonState::kCalibrated}};
    for (std::size_t i = 0; i < steps.size(); ++i) {
      HistoryEntry entry;
      entry.time = Timestamp(1'700'000'000'000'000'000 + static_cast<std::int64_t>(i) * 7);
      entry.event = steps[i].first;
      entry.state = steps[i].second;
      entry.radar = "front";
      entry.reason = "step " + std::to_string(i);
      if (i != 0) entry.calibration = CalibrationObject(0.001 * static_cast<double>(i));
      ASSERT_TRUE(store.AppendHistory(entry).ok());
      written.push_back(entry);
    }
    HistoryEntry other = written[0];
    other.radar = "rear";
    ASSERT_TRUE(store.AppendHistory(other).ok());
  }
  const Result<StoredState> stored = OpenStore(folder.path()).Load();
  ASSERT_TRUE(stored.ok()) << stored.error().ToString();
  ASSERT_EQ(stored->radars.size(), 2u);
  EXPECT_EQ(stored->radars[0].radar, "front");
  EXPECT_EQ(stored->radars[1].radar, "rear");
  EXPECT_FALSE(stored->radars[0].active.has_value());
  EXPECT_EQ(stored->radars[0].history.entries, written);
  EXPECT_TRUE(stored->radars[0].history.problems.empty());
  EXPECT_EQ(stored->radars[1].history.entries.size(), 1u);
}

TEST(StateStore, TornHistoryTailIsReportedThenRepairedByTheNextAppend) {
  TempFolder folder;
  const StateStore store = OpenStore(folder.path());
  HistoryEntry entry;
  entry.event = HistoryEvent::kCalibrationAccepted;
  entry.state = DaemonState::kCalibrated;
  entry.radar = "front";
  entry.calibration = CalibrationObject(0.0);
  ASSERT_TRUE(store.AppendHistory(entry).ok());
  const std::string whole = ReadWholeFile(store.HistoryPath("front"));
  WriteWholeFile(store.HistoryPath("front"), whole + whole.substr(0, 100));

  const Result<RadarState> torn = store.LoadRadar("front");
  ASSERT_TRUE(torn.ok());
  EXPECT_EQ(torn->history.entries.size(), 1u);
  ASSERT_EQ(torn->history.problems.size(), 1u);
  EXPECT_TRUE(torn->history.problems[0].torn_tail);
  EXPECT_EQ(torn->history.problems[0].line, 2u);
  // Loading only reads: the file is repaired by the next append.
  EXPECT_EQ(ReadWholeFile(store.HistoryPath("front")), whole + whole.substr(0, 100));

  entry.time = Timestamp(1);
  ASSERT_TRUE(store.AppendHistory(entry).ok());
  const Result<RadarState> repaired = store.LoadRadar("front");
  ASSERT_TRUE(repaired.ok());
  EXPECT_TRUE(repaired->history.problems.empty());
  ASSERT_EQ(repaired->history.entries.size(), 2u);
  EXPECT_EQ(repaired->history.entries[1], entry);
}

TEST(StateStore, LoadSkipsEntriesThatAreNoRadarFolders) {
  TempFolder folder;
  const StateStore store = OpenStore(folder.path());
  ASSERT_TRUE(store.WriteActive("front", Calibrated(0.0, 0)).ok());
  WriteWholeFile(folder.path() / "notes", "x");
  std::filesystem::create_directory(folder.path() / "Upper");
  std::filesystem::create_directory(folder.path() / "lost+found");
  WriteWholeFile(folder.path() / "Upper" / "active.json", "garbage");
  const Result<StoredState> stored = store.Load();
  ASSERT_TRUE(stored.ok()) << stored.error().ToString();
  ASSERT_EQ(stored->radars.size(), 1u);
  EXPECT_EQ(stored->radars[0].radar, "front");
  EXPECT_EQ(store.LoadRadar("Upper").error().code, ErrorCode::kInvalidArgument);
}

TEST(StateStore, OpenRemovesTheTemporaryFilesOfWritersThatDied) {
  TempFolder folder;
  const auto directory = folder.path() / "state";
  ASSERT_TRUE(OpenStore(directory).WriteActive("front", Calibrated(0.0, 0)).ok());
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  int status = 0;
  ::waitpid(child, &status, 0);
  const std::string stale = ".active.json.tmp." + std::to_string(child) + ".0.42";
  const std::string live = ".active.json.tmp." + std::to_string(::getpid()) + ".3.7";
  WriteWholeFile(directory / "front" / stale, "{\"torn\":");
  WriteWholeFile(directory / "front" / live, "{\"in progress\":");

  const StateStore store = OpenStore(directory);
  EXPECT_FALSE(std::filesystem::exists(directory / "front" / stale));
  EXPECT_TRUE(std::filesystem::exists(directory / "front" / live));
  EXPECT_TRUE(store.LoadRadar("front").ok());
}

}  // namespace
}  // namespace radcal::state
