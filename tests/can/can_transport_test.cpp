#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <linux/can.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <fstream>
#include <random>

#include "can_test_support.hpp"
#include "radcal/can/candump_log_transport.hpp"
#include "radcal/can/fake_can_transport.hpp"
#include "radcal/can/socketcan_transport.hpp"
#include "radcal/can/ti_can_radar_decoder.hpp"
#include "socketcan_frame.hpp"

namespace radcal::can {
namespace {

using ::testing::HasSubstr;
using Records = std::vector<io::CandumpRecord>;
using std::chrono::milliseconds;

Records SampleRecords() {
  std::mt19937_64 rng(5);
  Records records;
  for (std::uint32_t i = 0; i < 4; ++i) {
    const Records frame = testing::RecordsOf(testing::RandomRadarFrame(rng, i, 5 * i), {});
    records.insert(records.end(), frame.begin(), frame.end());
  }
  return records;
}

/// Drains a transport, returning the frames in order (timeouts are retried).
Records Drain(CanTransport& transport, Duration timeout) {
  Records out;
  while (true) {
    Result<CanReception> reception = transport.Receive(timeout);
    if (!reception.ok()) ADD_FAILURE() << reception.error().ToString();
    if (!reception.ok() || reception->kind == CanReception::Kind::kEndOfStream) return out;
    if (reception->kind == CanReception::Kind::kFrame) out.push_back(reception->record);
  }
}

TEST(FakeCanTransport, ReplaysItsScriptThenEnds) {
  const Records records = SampleRecords();
  platform::ManualClock clock;
  std::vector<FakeCanTransport::Step> script = FakeCanTransport::Frames({records[0], records[1]});
  script.push_back(FakeCanTransport::Timeout());
  script.push_back(FakeCanTransport::Fail({ErrorCode::kIoError, "can0 went down"}));
  script.push_back(FakeCanTransport::Frame(records[2]));
  FakeCanTransport transport(script, &clock);

  auto r = transport.Receive(milliseconds(50));
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->kind, CanReception::Kind::kFrame);
  EXPECT_EQ(r->record, records[0]);
  EXPECT_EQ(transport.Receive(milliseconds(50))->record, records[1]);
  EXPECT_EQ(transport.Receive(milliseconds(50))->kind, CanReception::Kind::kTimeout);
  EXPECT_EQ(clock.Now(), Timestamp(50'000'000));  // the timeout advanced simulated time
  r = transport.Receive(milliseconds(50));
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().message, "can0 went down");
  EXPECT_EQ(transport.Receive(milliseconds(50))->record, records[2]);
  EXPECT_EQ(transport.Receive(milliseconds(50))->kind, CanReception::Kind::kEndOfStream);
  EXPECT_EQ(transport.Receive(milliseconds(50))->kind, CanReception::Kind::kEndOfStream);
  EXPECT_EQ(transport.consumed(), 5U);  // kEndOfStream consumes no step
}

/// The seam: the same frames through the fake and through a replayed log decode identically.
TEST(CanTransportSeam, FakeAndLogReplayFeedTheSameDecoder) {
  const Records records = SampleRecords();
  const auto decode = [](CanTransport& transport) {
    TiCanRadarDecoder decoder(TiCanOptions{});
    std::vector<RadarFrame> frames;
    for (const io::CandumpRecord& record : Drain(transport, milliseconds(1))) {
      if (auto packet = decoder.Push(record.frame, record.stamp)) frames.push_back(packet->frame);
    }
    return frames;
  };
  FakeCanTransport fake(FakeCanTransport::Frames(records));
  CandumpLogTransport log(records, {});
  const std::vector<RadarFrame> from_fake = decode(fake);
  EXPECT_EQ(from_fake.size(), 4U);
  EXPECT_EQ(decode(log), from_fake);
}

TEST(CandumpLogTransport, ReplayOfAWrittenLogEqualsTheOriginalFrames) {
  testing::TempFolder folder;
  Records records = SampleRecords();
  records[1].interface = "can1";  // a log of two interfaces keeps each record's interface
  const auto path = folder.path() / "drive.log";
  ASSERT_TRUE(io::WriteCandumpLog(path, records).ok());
  auto transport = CandumpLogTransport::Open(path, {});
  ASSERT_TRUE(transport.ok()) << transport.error().ToString();
  EXPECT_EQ((*transport)->size(), records.size());
  EXPECT_TRUE((*transport)->line_errors().empty());
  EXPECT_EQ(Drain(**transport, milliseconds(0)), records);
}

TEST(CandumpLogTransport, BadLinesAreCollectedAndSkipped) {
  testing::TempFolder folder;
  const auto path = folder.path() / "bad.log";
  {
    std::ofstream out(path);
    out << "(0000000001.000000) can0 123#11\n(0000000001.5) can0 123#22\n"
           "(0000000002.000000) can0 123#33\n";
  }
  auto transport = CandumpLogTransport::Open(path, {});
  ASSERT_TRUE(transport.ok());
  ASSERT_EQ((*transport)->line_errors().size(), 1U);
  EXPECT_THAT((*transport)->line_errors()[0].message, HasSubstr(":2:"));
  EXPECT_EQ(Drain(**transport, milliseconds(0)).size(), 2U);

  auto missing = CandumpLogTransport::Open(folder.path() / "none.log", {});
  ASSERT_FALSE(missing.ok());
  CandumpReplayOptions bad_speed;
  bad_speed.speed = 0;
  auto invalid = CandumpLogTransport::Open(path, bad_speed);
  ASSERT_FALSE(invalid.ok());
  EXPECT_EQ(invalid.error().code, ErrorCode::kInvalidArgument);
}

Records RecordsAt(const std::vector<std::int64_t>& offsets_ms) {
  Records records;
  for (const std::int64_t offset : offsets_ms) {
    io::CanFrame frame;
    frame.id = 0x123;
    frame.len = 1;
    records.push_back({Timestamp(1'600'000'000'000'000'000 + offset * 1'000'000), "can0", frame});
  }
  return records;
}

TEST(CandumpLogTransport, RecordedPaceDeliversEachFrameWhenDue) {
  const Records records = RecordsAt({0, 30, 30, 250, 240});
  platform::ManualClock clock(Timestamp(7'000'000'000));
  CandumpReplayOptions options;
  options.pace = ReplayPace::kRecorded;
  CandumpLogTransport transport(records, options, &clock);
  const Timestamp start = clock.Now();
  std::vector<Timestamp> delivered_at;
  std::size_t timeouts = 0;
  while (true) {
    auto r = transport.Receive(milliseconds(100));
    ASSERT_TRUE(r.ok());
    if (r->kind == CanReception::Kind::kEndOfStream) break;
    if (r->kind == CanReception::Kind::kTimeout) {
      ++timeouts;
      continue;
    }
    EXPECT_EQ(r->record, records[delivered_at.size()]);  // stamps are the logged ones
    delivered_at.push_back(clock.Now());
  }
  // 250 ms ahead with a 100 ms timeout: two timeouts (at +130, +230 ms) before it is due. The
  // record stamped 240 ms after one of 250 ms is already due.
  EXPECT_EQ(timeouts, 2U);
  ASSERT_EQ(delivered_at.size(), 5U);
  const std::vector<std::int64_t> expected_ms = {0, 30, 30, 250, 250};
  for (std::size_t i = 0; i < 5; ++i) {
    EXPECT_EQ(delivered_at[i] - start, milliseconds(expected_ms[i])) << i;
  }
}

TEST(CandumpLogTransport, SpeedFactorScalesThePace) {
  platform::ManualClock clock;
  CandumpReplayOptions options;
  options.pace = ReplayPace::kRecorded;
  options.speed = 4.0;
  CandumpLogTransport transport(RecordsAt({0, 400}), options, &clock);
  ASSERT_EQ(transport.Receive(milliseconds(500))->kind, CanReception::Kind::kFrame);
  ASSERT_EQ(transport.Receive(milliseconds(500))->kind, CanReception::Kind::kFrame);
  EXPECT_EQ(clock.Now(), Timestamp(100'000'000));
}

/// The real clock: a 200 ms log takes at least 200 ms, and not much longer on a loaded machine
/// (the bound allows 150 ms of scheduling delay).
TEST(CandumpLogTransport, RecordedPaceOnTheSteadyClock) {
  CandumpReplayOptions options;
  options.pace = ReplayPace::kRecorded;
  CandumpLogTransport transport(RecordsAt({0, 100, 200}), options);
  const auto start = std::chrono::steady_clock::now();
  EXPECT_EQ(Drain(transport, milliseconds(50)).size(), 3U);
  const auto elapsed = std::chrono::steady_clock::now() - start;
  EXPECT_GE(elapsed, milliseconds(200));
  EXPECT_LT(elapsed, milliseconds(350));
  // As fast as possible: no waiting at all.
  CandumpLogTransport fast(RecordsAt({0, 100, 200}), {});
  const auto fast_start = std::chrono::steady_clock::now();
  EXPECT_EQ(Drain(fast, milliseconds(50)).size(), 3U);
  EXPECT_LT(std::chrono::steady_clock::now() - fast_start, milliseconds(50));
}

TEST(SocketCanTransport, FailsClearlyWhereTheKernelHasNoCan) {
  SocketCanOptions options;
  options.interface = "radcalnone0";
  const auto transport = SocketCanTransport::Open(options);
  ASSERT_FALSE(transport.ok());
  const int probe = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
  const int probe_errno = errno;
  if (probe >= 0) {
    ::close(probe);
    // A kernel with SocketCAN: the interface does not exist.
    EXPECT_EQ(transport.error().code, ErrorCode::kNotFound);
    EXPECT_THAT(transport.error().message, HasSubstr("no network interface 'radcalnone0'"));
    return;
  }
  ASSERT_EQ(probe_errno, EAFNOSUPPORT);
  EXPECT_EQ(transport.error().code, ErrorCode::kUnsupported);
  EXPECT_THAT(transport.error().message,
              HasSubstr("SocketCAN is not available in this kernel (socket(AF_CAN): Address "
                        "family not supported by protocol); load the can and can_raw modules"));
}

TEST(SocketCanTransport, RejectsInvalidOptionsBeforeTouchingTheKernel) {
  SocketCanOptions options;
  options.interface = "a-name-longer-than-15";
  auto transport = SocketCanTransport::Open(options);
  ASSERT_FALSE(transport.ok());
  EXPECT_EQ(transport.error().code, ErrorCode::kInvalidArgument);
  options.interface = "can0";
  options.filters.resize(513);
  transport = SocketCanTransport::Open(options);
  ASSERT_FALSE(transport.ok());
  EXPECT_THAT(transport.error().message, HasSubstr("513 filters"));
}

TEST(SocketCanFrame, ClassicFramesKeepTheirKindAndRawDlc) {
  can_frame raw{};
  raw.can_id = 0x123;
  raw.len = 3;
  raw.data[0] = 0xAA;
  raw.data[2] = 0xCC;
  io::CanFrame frame = internal::FromSocketCanFrame(raw);
  EXPECT_EQ(frame.id, 0x123U);
  EXPECT_FALSE(frame.extended);
  EXPECT_FALSE(frame.fd);
  EXPECT_EQ(frame.len, 3);
  EXPECT_EQ(frame.data[0], 0xAA);
  EXPECT_EQ(frame.data[2], 0xCC);
  EXPECT_EQ(frame.data[3], 0);

  raw.can_id = 0x18DAF110 | CAN_EFF_FLAG;
  raw.len = 8;
  raw.len8_dlc = 0xC;
  frame = internal::FromSocketCanFrame(raw);
  EXPECT_TRUE(frame.extended);
  EXPECT_EQ(frame.id, 0x18DAF110U);
  EXPECT_EQ(frame.len8_dlc, 0xC);
  EXPECT_TRUE(io::ValidateCanFrame(frame).ok());

  raw.can_id = 0x7FF | CAN_RTR_FLAG;
  raw.len = 5;
  frame = internal::FromSocketCanFrame(raw);
  EXPECT_TRUE(frame.rtr);
  EXPECT_EQ(frame.len, 5);
  EXPECT_EQ(frame.len8_dlc, 0);
  EXPECT_EQ(frame.data[0], 0);  // a remote request carries no data
  EXPECT_TRUE(io::ValidateCanFrame(frame).ok());

  raw.can_id = CAN_ERR_FLAG | 0x4;
  raw.len = 8;
  frame = internal::FromSocketCanFrame(raw);
  EXPECT_TRUE(frame.error_frame);
  EXPECT_FALSE(frame.extended);
  EXPECT_EQ(frame.id, 0x4U);
}

TEST(SocketCanFrame, FdFramesKeepTheirFlags) {
  canfd_frame raw{};
  raw.can_id = 0xC1 | CAN_EFF_FLAG;
  raw.len = 48;
  raw.flags = CANFD_BRS | CANFD_FDF;
  for (int i = 0; i < 48; ++i) raw.data[i] = static_cast<std::uint8_t>(i);
  const io::CanFrame frame = internal::FromSocketCanFdFrame(raw);
  EXPECT_TRUE(frame.fd);
  EXPECT_TRUE(frame.extended);
  EXPECT_EQ(frame.id, 0xC1U);
  EXPECT_EQ(frame.fd_flags, io::kCanFdBrs | io::kCanFdFdf);
  EXPECT_EQ(frame.len, 48);
  EXPECT_EQ(frame.data[47], 47);
  EXPECT_TRUE(io::ValidateCanFrame(frame).ok());
}

TEST(SocketCanFrame, FiltersAlwaysMatchKindAndExcludeRemoteRequests) {
  const std::vector<CanIdFilter> filters = {{0xC1, 0x1FFFF8FF, true}, {0x123, 0x7FF, false}};
  const std::vector<can_filter> raw = internal::ToSocketCanFilters(filters);
  ASSERT_EQ(raw.size(), 2U);
  EXPECT_EQ(raw[0].can_id, 0xC1U | CAN_EFF_FLAG);
  EXPECT_EQ(raw[0].can_mask, 0x1FFFF8FFU | CAN_EFF_FLAG | CAN_RTR_FLAG);
  EXPECT_EQ(raw[1].can_id, 0x123U);
  EXPECT_EQ(raw[1].can_mask, 0x7FFU | CAN_EFF_FLAG | CAN_RTR_FLAG);
}

}  // namespace
}  // namespace radcal::can
