#include "radcal/can/candump_recorder.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <random>
#include <sstream>

#include "can_test_support.hpp"
#include "radcal/can/candump_log_transport.hpp"
#include "radcal/can/candump_log_writer.hpp"
#include "radcal/can/fake_can_transport.hpp"

namespace radcal::can {
namespace {

using ::testing::HasSubstr;
using Records = std::vector<io::CandumpRecord>;
using std::chrono::milliseconds;

Records SampleRecords() {
  std::mt19937_64 rng(9);
  Records records;
  for (std::uint32_t i = 0; i < 3; ++i) {
    const Records frame = testing::RecordsOf(testing::RandomRadarFrame(rng, i, 7 * i), {});
    records.insert(records.end(), frame.begin(), frame.end());
  }
  io::CanFrame classic;  // a foreign classic frame and a remote request: a recorder keeps all
  classic.id = 0x7E8;
  classic.len = 2;
  classic.data[0] = 0x41;
  records.push_back({records.back().stamp, "can0", classic});
  io::CanFrame remote;
  remote.id = 0x100;
  remote.rtr = true;
  remote.len = 4;
  records.push_back({records.back().stamp, "can0", remote});
  return records;
}

std::string ReadText(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

TEST(RecordCandump, RecordThenReplayGivesTheSameFrames) {
  testing::TempFolder folder;
  const Records records = SampleRecords();
  std::vector<FakeCanTransport::Step> script;
  for (const io::CandumpRecord& record : records) {
    script.push_back(FakeCanTransport::Frame(record));
    script.push_back(FakeCanTransport::Timeout());  // quiet bus between frames is not recorded
  }
  FakeCanTransport transport(script);
  const auto path = folder.path() / "drive.log";
  const auto recording = RecordCandump(transport, path, {});
  ASSERT_TRUE(recording.ok()) << recording.error().ToString();
  EXPECT_EQ(recording->frames_written, records.size());
  EXPECT_EQ(recording->unwritable_frames, 0U);
  EXPECT_EQ(recording->end, RecordingEnd::kEndOfStream);

  // The shared writer: the file is exactly what io::FormatCandumpLog makes of the records.
  const auto expected_text = io::FormatCandumpLog(records);
  ASSERT_TRUE(expected_text.ok());
  EXPECT_EQ(ReadText(path), *expected_text);

  auto replay = CandumpLogTransport::Open(path, {});
  ASSERT_TRUE(replay.ok());
  Records replayed;
  while (true) {
    auto r = (*replay)->Receive(milliseconds(0));
    ASSERT_TRUE(r.ok());
    if (r->kind == CanReception::Kind::kEndOfStream) break;
    replayed.push_back(r->record);
  }
  EXPECT_EQ(replayed, records);
}

TEST(RecordCandump, StopsWhenTheDurationHasPassed) {
  testing::TempFolder folder;
  const Records records = SampleRecords();
  platform::ManualClock clock;
  std::vector<FakeCanTransport::Step> script = {FakeCanTransport::Frame(records[0])};
  for (int i = 0; i < 100; ++i) script.push_back(FakeCanTransport::Timeout());
  script.push_back(FakeCanTransport::Frame(records[1]));  // after the end: never read
  FakeCanTransport transport(script, &clock);
  CandumpRecorderOptions options;
  options.duration = milliseconds(1050);
  options.poll_interval = milliseconds(100);
  const auto recording =
      RecordCandump(transport, folder.path() / "a.log", options, nullptr, &clock);
  ASSERT_TRUE(recording.ok());
  EXPECT_EQ(recording->end, RecordingEnd::kDurationElapsed);
  EXPECT_EQ(recording->frames_written, 1U);
  // Ten full polls of 100 ms, then one cut to the 50 ms left: exactly the duration.
  EXPECT_EQ(recording->elapsed, milliseconds(1050));
  EXPECT_EQ(transport.consumed(), 12U);
}

TEST(RecordCandump, StopsOnRequest) {
  testing::TempFolder folder;
  std::atomic<bool> stop{true};
  FakeCanTransport transport(FakeCanTransport::Frames(SampleRecords()));
  const auto recording = RecordCandump(transport, folder.path() / "b.log", {}, &stop);
  ASSERT_TRUE(recording.ok());
  EXPECT_EQ(recording->end, RecordingEnd::kStopRequested);
  EXPECT_EQ(recording->frames_written, 0U);
  EXPECT_TRUE(std::filesystem::exists(folder.path() / "b.log"));
}

TEST(RecordCandump, TransportErrorKeepsWhatWasRecorded) {
  testing::TempFolder folder;
  const Records records = SampleRecords();
  std::vector<FakeCanTransport::Step> script = FakeCanTransport::Frames({records[0], records[1]});
  script.push_back(
      FakeCanTransport::Fail({ErrorCode::kIoError, "can0 went down (Network is down)"}));
  FakeCanTransport transport(script);
  const auto path = folder.path() / "c.log";
  const auto recording = RecordCandump(transport, path, {});
  ASSERT_FALSE(recording.ok());
  EXPECT_EQ(recording.error().code, ErrorCode::kIoError);
  EXPECT_EQ(recording.error().message,
            "recording stopped after 2 frames: can0 went down (Network is down)");
  const auto log = io::ReadCandumpLog(path, io::CandumpReadMode::kStrict);
  ASSERT_TRUE(log.ok());
  EXPECT_EQ(log->records, Records({records[0], records[1]}));
}

TEST(RecordCandump, NeverOverwritesAnEarlierLog) {
  testing::TempFolder folder;
  const auto path = folder.path() / "old.log";
  { std::ofstream(path) << "(0000000001.000000) can0 123#11\n"; }
  FakeCanTransport transport(FakeCanTransport::Frames(SampleRecords()));
  const auto recording = RecordCandump(transport, path, {});
  ASSERT_FALSE(recording.ok());
  EXPECT_EQ(recording.error().code, ErrorCode::kInvalidArgument);
  EXPECT_THAT(recording.error().message, HasSubstr("exists already"));
  EXPECT_EQ(ReadText(path), "(0000000001.000000) can0 123#11\n");
  EXPECT_EQ(transport.consumed(), 0U);

  const auto no_folder = RecordCandump(transport, folder.path() / "missing" / "x.log", {});
  ASSERT_FALSE(no_folder.ok());
  EXPECT_EQ(no_folder.error().code, ErrorCode::kNotFound);
}

TEST(CandumpLogWriter, EveryLineIsInTheFileAsSoonAsItIsAppended) {
  testing::TempFolder folder;
  const Records records = SampleRecords();
  const auto path = folder.path() / "live.log";
  auto writer = CandumpLogWriter::Create(path);
  ASSERT_TRUE(writer.ok());
  for (std::size_t i = 0; i < 3; ++i) {
    ASSERT_TRUE((*writer)->Append(records[i]).ok());
    // Read back while the writer is still open, as after a crash: nothing is held back.
    const auto log = io::ReadCandumpLog(path, io::CandumpReadMode::kStrict);
    ASSERT_TRUE(log.ok());
    EXPECT_EQ(log->records, Records(records.begin(), records.begin() + i + 1));
  }
  io::CandumpRecord invalid = records[0];
  invalid.frame.len = 65;
  const Status rejected = (*writer)->Append(invalid);
  ASSERT_FALSE(rejected.ok());
  EXPECT_EQ(rejected.error().code, ErrorCode::kInvalidArgument);
  EXPECT_EQ((*writer)->lines(), 3U);
  EXPECT_TRUE((*writer)->Close().ok());
  const Status after_close = (*writer)->Append(records[0]);
  ASSERT_FALSE(after_close.ok());
  EXPECT_EQ(after_close.error().code, ErrorCode::kFailedPrecondition);
}

TEST(RecordCandump, UnwritableFramesAreCountedAndSkipped) {
  testing::TempFolder folder;
  Records records = SampleRecords();
  io::CandumpRecord invalid = records[0];
  invalid.frame.len = 65;
  FakeCanTransport transport(FakeCanTransport::Frames({records[0], invalid, records[1]}));
  const auto recording = RecordCandump(transport, folder.path() / "d.log", {});
  ASSERT_TRUE(recording.ok());
  EXPECT_EQ(recording->frames_written, 2U);
  EXPECT_EQ(recording->unwritable_frames, 1U);
}

TEST(CandumpRecorderOptions, RejectsNonPositiveTimes) {
  CandumpRecorderOptions options;
  EXPECT_TRUE(options.IsValid());
  options.duration = Duration(0);
  std::string why;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_EQ(why, "duration must be positive");
  options = {};
  options.poll_interval = Duration(0);
  EXPECT_FALSE(options.IsValid());
}

}  // namespace
}  // namespace radcal::can
