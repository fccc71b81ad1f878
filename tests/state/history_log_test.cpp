#include "radcal/state/history_log.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "state_test_support.hpp"

namespace radcal::state {
namespace {

using nlohmann::json;
using testing::CalibrationObject;
using testing::ReadWholeFile;
using testing::TempFolder;
using testing::WriteWholeFile;

HistoryEntry Entry(std::int64_t time_ns, HistoryEvent event, DaemonState state,
                   json calibration = nullptr) {
  HistoryEntry entry;
  entry.time = Timestamp(time_ns);
  entry.event = event;
  entry.state = state;
  entry.radar = "front";
  entry.reason = "reason " + std::to_string(time_ns);
  entry.calibration = std::move(calibration);
  return entry;
}

std::string Line(const HistoryEntry& entry) {
  Result<std::string> line = FormatHistoryLine(entry);
  EXPECT_TRUE(line.ok()) << line.error().ToString();
  return line.ok() ? *line : std::string();
}

TEST(FormatHistoryLine, WritesOneLineWithTheExactTimeFirstAndNoCalibrationWhenThereIsNone) {
  HistoryEntry entry =
      Entry(1'700'000'012'500'000'001, HistoryEvent::kRollback, DaemonState::kUncalibrated);
  entry.reason = "operator: \"undo\"\nsecond line";
  EXPECT_EQ(Line(entry),
            "{\"time_s\":1700000012.500000001,\"event\":\"rollback\",\"radar\":\"front\","
            "\"reason\":\"operator: \\\"undo\\\"\\nsecond line\",\"state\":\"uncalibrated\"}\n");
}

TEST(FormatHistoryLine, TimeIsAJsonNumberAndTheCalibrationAnObject) {
  const std::string line = Line(Entry(-1, HistoryEvent::kCalibrationAccepted,
                                      DaemonState::kCalibrated, CalibrationObject(0.025)));
  ASSERT_EQ(line.find('\n'), line.size() - 1);
  const json parsed = json::parse(line);
  EXPECT_TRUE(parsed["time_s"].is_number_float());
  EXPECT_EQ(line.substr(0, 23), "{\"time_s\":-0.000000001,");
  EXPECT_EQ(parsed["calibration"], CalibrationObject(0.025));
}

TEST(FormatHistoryLine, RefusesInvalidRadarNamesAndCalibrationsThatAreNoObjects) {
  HistoryEntry entry = Entry(0, HistoryEvent::kDriftSuspected, DaemonState::kSuspect);
  for (const char* name : {"", "Front", "../x", ".", "a/b", "radar 1"}) {
    entry.radar = name;
    const Result<std::string> line = FormatHistoryLine(entry);
    ASSERT_FALSE(line.ok()) << name;
    EXPECT_EQ(line.error().code, ErrorCode::kInvalidArgument);
  }
  entry.radar = "front";
  entry.calibration = json::array({1, 2});
  EXPECT_FALSE(FormatHistoryLine(entry).ok());
}

TEST(FormatHistoryLine, ReplacesInvalidUtf8InsteadOfThrowing) {
  HistoryEntry entry = Entry(0, HistoryEvent::kCalibrationRejected, DaemonState::kUncalibrated);
  entry.reason = std::string("bad \xff byte");
  const std::string line = Line(entry);
  const HistoryContents read = ParseHistory(line, "h");
  ASSERT_EQ(read.entries.size(), 1u);
  EXPECT_EQ(read.entries[0].reason, "bad \xef\xbf\xbd byte");
}

TEST(ParseHistory, RoundTripsEveryEventStateAndExactTimes) {
  const std::vector<std::int64_t> times = {0, -1, 1'700'000'000'123'456'789,
                                           std::numeric_limits<std::int64_t>::max(),
                                           std::numeric_limits<std::int64_t>::min()};
  const std::vector<HistoryEvent> events = {
      HistoryEvent::kCalibrationAccepted, HistoryEvent::kCalibrationRejected,
      HistoryEvent::kDriftSuspected,      HistoryEvent::kDriftConfirmed,
      HistoryEvent::kCalibrationAdopted,  HistoryEvent::kRollback};
  const std::vector<DaemonState> states = {DaemonState::kUncalibrated, DaemonState::kCalibrated,
                                           DaemonState::kSuspect, DaemonState::kDrifted};
  std::vector<HistoryEntry> written;
  std::string text;
  for (std::size_t i = 0; i < 12; ++i) {
    written.push_back(
        Entry(times[i % times.size()], events[i % events.size()], states[i % states.size()],
              i % 2 == 0 ? CalibrationObject(0.001 * static_cast<double>(i)) : json(nullptr)));
    text += Line(written.back());
  }
  const HistoryContents read = ParseHistory(text, "history.jsonl", "front");
  EXPECT_TRUE(read.problems.empty()) << read.problems.front().message;
  EXPECT_EQ(read.entries, written);
}

TEST(ParseHistory, TornLastLineWithoutNewlineIsReportedAndSkipped) {
  const std::string first = Line(Entry(1, HistoryEvent::kCalibrationAccepted,
                                       DaemonState::kCalibrated, CalibrationObject(0.0)));
  const std::string second = Line(Entry(2, HistoryEvent::kDriftSuspected, DaemonState::kSuspect));
  const std::string torn = second.substr(0, second.size() / 2);
  const HistoryContents read = ParseHistory(first + second + torn, "h.jsonl");
  ASSERT_EQ(read.entries.size(), 2u);
  EXPECT_EQ(read.entries[1].time, Timestamp(2));
  ASSERT_EQ(read.problems.size(), 1u);
  EXPECT_TRUE(read.problems[0].torn_tail);
  EXPECT_EQ(read.problems[0].line, 3u);
  EXPECT_EQ(read.problems[0].message.rfind("h.jsonl:3: last line has no newline", 0), 0u)
      << read.problems[0].message;
}

TEST(ParseHistory, LastLineThatIsNoJsonIsTornEvenWithANewline) {
  // What a power loss can leave: the file grew, the data did not reach the disk.
  const std::string first = Line(Entry(1, HistoryEvent::kDriftConfirmed, DaemonState::kDrifted));
  const HistoryContents read = ParseHistory(first + std::string(40, '\0') + "\n", "h");
  ASSERT_EQ(read.entries.size(), 1u);
  ASSERT_EQ(read.problems.size(), 1u);
  EXPECT_TRUE(read.problems[0].torn_tail);
  EXPECT_EQ(read.problems[0].line, 2u);
}

TEST(ParseHistory, CorruptMiddleLineIsReportedWithItsNumberAndTheRestKept) {
  const std::string a = Line(Entry(1, HistoryEvent::kCalibrationAccepted, DaemonState::kCalibrated,
                                   CalibrationObject(0.0)));
  const std::string b = Line(Entry(3, HistoryEvent::kDriftSuspected, DaemonState::kSuspect));
  const HistoryContents read = ParseHistory(a + "{\"time_s\":2.0,\"eve\n" + b, "state/h.jsonl");
  ASSERT_EQ(read.entries.size(), 2u);
  EXPECT_EQ(read.entries[0].time, Timestamp(1));
  EXPECT_EQ(read.entries[1].time, Timestamp(3));
  ASSERT_EQ(read.problems.size(), 1u);
  EXPECT_FALSE(read.problems[0].torn_tail);
  EXPECT_EQ(read.problems[0].line, 2u);
  EXPECT_EQ(read.problems[0].message.rfind("state/h.jsonl:2: not JSON", 0), 0u)
      << read.problems[0].message;
}

TEST(ParseHistory, LinesThatAreJsonButNoEntryAreReportedWithTheirNumbers) {
  const std::string good =
      Line(Entry(5, HistoryEvent::kRollback, DaemonState::kCalibrated, CalibrationObject(0.0)));
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"[1, 2]", "not a JSON object"},
      {R"({"event":"rollback","state":"calibrated","radar":"front","reason":""})", "no time_s"},
      {R"({"time_s":"1.0","event":"rollback","state":"calibrated","radar":"front","reason":""})",
       "time_s is not a number"},
      {R"({"time_s":1e9,"event":"rollback","state":"calibrated","radar":"front","reason":""})",
       "time_s: "},
      {R"({"time_s":0.1234567891,"event":"rollback","state":"calibrated","radar":"front",)"
       R"("reason":""})",
       "time_s: "},
      {R"({"time_s":1.0,"event":"exploded","state":"calibrated","radar":"front","reason":""})",
       "unknown event 'exploded'"},
      {R"({"time_s":1.0,"event":"rollback","state":"lost","radar":"front","reason":""})",
       "unknown state 'lost'"},
      {R"({"time_s":1.0,"event":"rollback","state":"calibrated","radar":"front"})", "no reason"},
      {R"({"time_s":1.0,"event":"rollback","state":"calibrated","radar":"Front","reason":""})",
       "invalid radar name 'Front'"},
      {R"({"time_s":1.0,"event":"rollback","state":"calibrated","radar":"rear","reason":""})",
       "an entry of radar 'rear' in the history of 'front'"},
      {R"({"time_s":1.0,"event":"rollback","state":"calibrated","radar":"front","reason":"",)"
       R"("calibration":[1]})",
       "calibration is not a JSON object"},
  };
  std::string text = good;
  for (const auto& [line, what] : bad) text += line + "\n" + good;
  const HistoryContents read = ParseHistory(text, "h", "front");
  EXPECT_EQ(read.entries.size(), bad.size() + 1);
  ASSERT_EQ(read.problems.size(), bad.size());
  for (std::size_t i = 0; i < bad.size(); ++i) {
    const HistoryProblem& problem = read.problems[i];
    EXPECT_EQ(problem.line, 2 * i + 2);
    EXPECT_FALSE(problem.torn_tail);
    EXPECT_EQ(problem.message.rfind("h:" + std::to_string(2 * i + 2) + ": " + bad[i].second, 0), 0u)
        << problem.message;
  }
}

TEST(ParseHistory, AnEntryThatIsNoEntryOnTheLastLineIsNotTorn) {
  // Complete JSON with its newline was a finished append: it is damaged, not torn, and stays.
  const HistoryContents read = ParseHistory("{\"time_s\":1.0}\n", "h");
  ASSERT_EQ(read.problems.size(), 1u);
  EXPECT_FALSE(read.problems[0].torn_tail);
}

TEST(ParseHistory, IgnoresMembersItDoesNotKnow) {
  const HistoryContents read = ParseHistory(
      R"({"time_s":1.5,"event":"rollback","state":"calibrated","radar":"front","reason":"r",)"
      R"("calibration":{"status":"ok"},"window_begin_s":1.0,"extra":{"time_s":"x"}})"
      "\n",
      "h");
  ASSERT_TRUE(read.problems.empty()) << read.problems[0].message;
  ASSERT_EQ(read.entries.size(), 1u);
  EXPECT_EQ(read.entries[0].time, Timestamp(1'500'000'000));
  EXPECT_EQ(read.entries[0].calibration, json({{"status", "ok"}}));
}

TEST(ReadHistoryFile, MissingFileIsAnEmptyHistory) {
  TempFolder folder;
  const Result<HistoryContents> read = ReadHistoryFile(folder.path() / "history.jsonl");
  ASSERT_TRUE(read.ok()) << read.error().ToString();
  EXPECT_TRUE(read->entries.empty());
  EXPECT_TRUE(read->problems.empty());
}

TEST(AppendHistoryFile, CreatesTheFileAndAppendsWholeLines) {
  TempFolder folder;
  const auto path = folder.path() / "history.jsonl";
  const HistoryEntry a = Entry(1, HistoryEvent::kCalibrationAccepted, DaemonState::kCalibrated,
                               CalibrationObject(0.01));
  const HistoryEntry b = Entry(2, HistoryEvent::kCalibrationAdopted, DaemonState::kCalibrated,
                               CalibrationObject(0.01));
  ASSERT_TRUE(AppendHistoryFile(path, a).ok());
  ASSERT_TRUE(AppendHistoryFile(path, b).ok());
  EXPECT_EQ(ReadWholeFile(path), Line(a) + Line(b));
  EXPECT_EQ(folder.Entries(), (std::set<std::string>{"history.jsonl"}));
}

TEST(AppendHistoryFile, TruncatesATornTailAwayBeforeAppending) {
  TempFolder folder;
  const auto path = folder.path() / "history.jsonl";
  const std::string good =
      Line(Entry(1, HistoryEvent::kCalibrationAccepted, DaemonState::kCalibrated)) +
      Line(Entry(2, HistoryEvent::kDriftSuspected, DaemonState::kSuspect));
  const HistoryEntry next = Entry(3, HistoryEvent::kDriftConfirmed, DaemonState::kDrifted);
  const std::vector<std::string> tails = {
      "{\"time_s\":2.5,\"event\":\"drift_",  // no newline
      std::string(100, '\0') + "\n",         // no JSON, with a newline
      "\n",                                  // an empty last line
  };
  for (const std::string& tail : tails) {
    WriteWholeFile(path, good + tail);
    ASSERT_TRUE(AppendHistoryFile(path, next).ok());
    const std::string text = ReadWholeFile(path);
    EXPECT_EQ(text, good + Line(next));
    const HistoryContents read = ParseHistory(text, "h");
    EXPECT_TRUE(read.problems.empty());
    EXPECT_EQ(read.entries.size(), 3u);
  }
}

TEST(AppendHistoryFile, AFileThatIsOnlyATornLineStartsOver) {
  TempFolder folder;
  const auto path = folder.path() / "history.jsonl";
  WriteWholeFile(path, "{\"time_s\":1.0,\"ev");
  const HistoryEntry entry = Entry(4, HistoryEvent::kRollback, DaemonState::kUncalibrated);
  ASSERT_TRUE(AppendHistoryFile(path, entry).ok());
  EXPECT_EQ(ReadWholeFile(path), Line(entry));
}

TEST(AppendHistoryFile, FindsTheStartOfATornLineLongerThanOneReadChunk) {
  TempFolder folder;
  const auto path = folder.path() / "history.jsonl";
  HistoryEntry long_entry = Entry(1, HistoryEvent::kCalibrationRejected, DaemonState::kSuspect);
  long_entry.reason = std::string(150'000, 'r');
  const std::string long_line = Line(long_entry);
  // Torn and valid last lines that span several 64 KiB chunks.
  WriteWholeFile(path, long_line + long_line.substr(0, 140'000));
  const HistoryEntry next =
      Entry(2, HistoryEvent::kRollback, DaemonState::kCalibrated, CalibrationObject(0.0));
  ASSERT_TRUE(AppendHistoryFile(path, next).ok());
  ASSERT_TRUE(AppendHistoryFile(path, long_entry).ok());
  ASSERT_TRUE(AppendHistoryFile(path, next).ok());
  EXPECT_EQ(ReadWholeFile(path), long_line + Line(next) + long_line + Line(next));
}

TEST(AppendHistoryFile, LeavesADamagedLineBeforeTheLastAsItIs) {
  TempFolder folder;
  const auto path = folder.path() / "history.jsonl";
  const std::string a =
      Line(Entry(1, HistoryEvent::kCalibrationAccepted, DaemonState::kCalibrated));
  const std::string damaged = "{\"time_s\":1.0}\n";
  WriteWholeFile(path, a + "garbage\n" + a + damaged);
  const HistoryEntry next = Entry(2, HistoryEvent::kRollback, DaemonState::kCalibrated);
  ASSERT_TRUE(AppendHistoryFile(path, next).ok());
  EXPECT_EQ(ReadWholeFile(path), a + "garbage\n" + a + damaged + Line(next));
  const HistoryContents read = ParseHistory(ReadWholeFile(path), "h");
  EXPECT_EQ(read.entries.size(), 3u);
  ASSERT_EQ(read.problems.size(), 2u);
  EXPECT_EQ(read.problems[0].line, 2u);
  EXPECT_EQ(read.problems[1].line, 4u);
}

TEST(AppendHistoryFile, ErrorsNameThePath) {
  TempFolder folder;
  const auto path = folder.path() / "missing_folder" / "history.jsonl";
  const Status status =
      AppendHistoryFile(path, Entry(1, HistoryEvent::kRollback, DaemonState::kCalibrated));
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.error().code, ErrorCode::kNotFound);
  EXPECT_EQ(status.error().message.rfind(path.string() + ": open for appending", 0), 0u)
      << status.error().message;

  HistoryEntry invalid = Entry(1, HistoryEvent::kRollback, DaemonState::kCalibrated);
  invalid.radar = "No";
  const Status refused = AppendHistoryFile(folder.path() / "history.jsonl", invalid);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().code, ErrorCode::kInvalidArgument);
  EXPECT_EQ(refused.error().message.rfind((folder.path() / "history.jsonl").string(), 0), 0u);
  EXPECT_TRUE(folder.Entries().empty());
}

}  // namespace
}  // namespace radcal::state
