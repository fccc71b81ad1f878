// The live CAN radar source through FakeCanTransport, on host clocks the test controls: kernel
// stamps on CLOCK_REALTIME are mapped onto CLOCK_MONOTONIC with the offset sampled at receipt, so
// a wall-clock step of an hour in the middle of the stream leaves the mapped stamps continuous;
// radars sharing the bus each get their own frames.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdint>
#include <memory>
#include <vector>

#include "radcal/can/fake_can_transport.hpp"
#include "radcal/can/ti_can_encoder.hpp"
#include "radcal/sources/live_radar_sources.hpp"
#include "radcal/ti_mmwave/frame_packet.hpp"

namespace radcal::sources {
namespace {

using std::chrono::milliseconds;

constexpr std::int64_t kMs = 1'000'000;
constexpr std::int64_t kFramePeriodNs = 100 * kMs;  // 10 Hz radar
constexpr std::int64_t kCanSpacingNs = 200'000;     // 0.2 ms between CAN frames of a packet
constexpr std::int64_t kReadLatencyNs = 50'000;     // kernel stamp to the source's reading
constexpr std::int64_t kWallEpochNs = 1'700'000'000LL * 1'000'000'000LL;
constexpr std::int64_t kHourNs = 3'600'000LL * kMs;

RadarFrame MakeFrame(std::uint32_t number) {
  RadarFrame frame;
  frame.frame_number = number;
  for (int i = 0; i < 20; ++i) {
    RadarPoint point;
    point.x_m = static_cast<float>(i) * 0.5f - 5.0f;
    point.y_m = 4.0f + static_cast<float>(number % 7);
    point.z_m = 0.25f;
    point.doppler_mps = -0.5f;
    frame.points.push_back(point);
  }
  return frame;
}

/// One CAN record of the script with the host's monotonic time at which it was received.
struct Received {
  io::CandumpRecord record;
  Timestamp monotonic;
  std::int64_t wall_offset_ns;  // CLOCK_REALTIME - CLOCK_MONOTONIC when it was read
};

/// `frames` radar frames of one sensor; the wall clock steps by `step_ns` just before frame
/// `step_at`. With `step_inside_read`, the step falls between the kernel's stamp of that frame's
/// header and its reading.
std::vector<Received> Script(int frames, std::uint32_t sensor_offset, int step_at,
                             std::int64_t step_ns, bool step_inside_read) {
  can::TiCanOptions options;
  options.sensor_offset = sensor_offset;
  std::vector<Received> script;
  for (int k = 0; k < frames; ++k) {
    const std::vector<std::uint8_t> packet =
        ti_mmwave::EncodeFramePacket(MakeFrame(static_cast<std::uint32_t>(k)));
    Result<std::vector<io::CanFrame>> encoded = can::EncodeTiCanFrames(packet, options);
    EXPECT_TRUE(encoded.ok());
    for (std::size_t j = 0; j < encoded->size(); ++j) {
      const Timestamp monotonic(1'000 * kMs + k * kFramePeriodNs +
                                static_cast<std::int64_t>(j) * kCanSpacingNs);
      const bool stepped = k >= step_at;
      const std::int64_t offset = kWallEpochNs + (stepped ? step_ns : 0);
      // The kernel stamped it on the wall clock of its arrival, before or after the step.
      const bool stamped_before_step = step_inside_read && k == step_at && j == 0;
      const std::int64_t stamp_offset = stamped_before_step ? kWallEpochNs : offset;
      io::CandumpRecord record;
      record.interface = "can0";
      record.frame = (*encoded)[j];
      record.stamp = Timestamp(monotonic.ns() + stamp_offset);
      script.push_back({record, monotonic + Duration(kReadLatencyNs), offset});
    }
  }
  return script;
}

/// Host clocks that follow the script: read while step i is handled, they give that step's times.
struct ScriptedClocks {
  const std::vector<Received>* script = nullptr;
  const can::FakeCanTransport* transport = nullptr;

  const Received& Current() const {
    const std::size_t consumed = transport->consumed();
    return (*script)[consumed == 0 ? 0 : std::min(consumed, script->size()) - 1];
  }
  HostClocks Clocks() const {
    return {[this] { return Current().monotonic; },
            [this] { return Current().monotonic + Duration(Current().wall_offset_ns); }};
  }
};

std::vector<RadarFrame> Drain(RadarSource& source) {
  std::vector<RadarFrame> frames;
  RadarFrame frame;
  while (source.Next(std::chrono::seconds(5), &frame) == NextResult::kItem) frames.push_back(frame);
  return frames;
}

struct Fixture {
  std::vector<Received> script;
  ScriptedClocks clocks;
  can::FakeCanTransport* transport = nullptr;

  Result<std::unique_ptr<RadarSource>> Open(std::uint32_t sensor_offset) {
    std::vector<can::FakeCanTransport::Step> steps;
    for (const Received& r : script) steps.push_back(can::FakeCanTransport::Frame(r.record));
    auto owned = std::make_shared<std::unique_ptr<can::FakeCanTransport>>(
        std::make_unique<can::FakeCanTransport>(std::move(steps)));
    transport = owned->get();
    clocks = {&script, transport};
    CanRadarSourceOptions options;
    options.description = "fake can0";
    options.ti_can.sensor_offset = sensor_offset;
    options.clocks = clocks.Clocks();
    options.capacity = 1024;
    options.open_transport = [owned]() -> Result<std::unique_ptr<can::CanTransport>> {
      if (!*owned) return Error{ErrorCode::kIoError, "the fake opens once"};
      return std::unique_ptr<can::CanTransport>(std::move(*owned));
    };
    return OpenCanRadarSource(std::move(options));
  }
};

class WallClockStepTest : public ::testing::TestWithParam<std::int64_t> {};

TEST_P(WallClockStepTest, MappedStampsStayContinuous) {
  Fixture fixture;
  fixture.script = Script(30, 0, 15, GetParam(), /*step_inside_read=*/false);
  Result<std::unique_ptr<RadarSource>> source = fixture.Open(0);
  ASSERT_TRUE(source.ok()) << source.error().ToString();
  const std::vector<RadarFrame> frames = Drain(**source);
  ASSERT_EQ(frames.size(), 30u);
  for (std::size_t k = 0; k < frames.size(); ++k) {
    EXPECT_EQ(frames[k].frame_number, k);
    // The header's monotonic arrival, exactly: the hour moved the offset, not the stamp.
    EXPECT_EQ(frames[k].stamp.ns(), 1'000 * kMs + static_cast<std::int64_t>(k) * kFramePeriodNs)
        << k;
  }
  const SourceHealth health = (*source)->Health();
  EXPECT_EQ(health.errors.count("implausible_stamps"), 0u);
  EXPECT_EQ(health.end_reason, "end of stream");
}

TEST_P(WallClockStepTest, AStepBetweenStampAndReadingCostsOneReadingTime) {
  Fixture fixture;
  fixture.script = Script(30, 0, 15, GetParam(), /*step_inside_read=*/true);
  Result<std::unique_ptr<RadarSource>> source = fixture.Open(0);
  ASSERT_TRUE(source.ok()) << source.error().ToString();
  const std::vector<RadarFrame> frames = Drain(**source);
  ASSERT_EQ(frames.size(), 30u);
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const std::int64_t arrival = 1'000 * kMs + static_cast<std::int64_t>(k) * kFramePeriodNs;
    // Frame 15's header stamp lies an hour off: it is replaced by the time it was read.
    EXPECT_EQ(frames[k].stamp.ns(), arrival + (k == 15 ? kReadLatencyNs : 0)) << k;
  }
  EXPECT_EQ((*source)->Health().errors.at("implausible_stamps"), 1u);
}

INSTANTIATE_TEST_SUITE_P(PlusAndMinusAnHour, WallClockStepTest,
                         ::testing::Values(kHourNs, -kHourNs));

TEST(LiveCanRadarSourceTest, RadarsSharingABusEachTakeTheirOwnFrames) {
  // Two sensors interleaved on one bus, packet by packet.
  const std::vector<Received> front = Script(10, 0x000, 100, 0, false);
  const std::vector<Received> rear = Script(10, 0x100, 100, 0, false);
  std::vector<Received> bus;
  std::size_t i = 0, j = 0;
  while (i < front.size() || j < rear.size()) {
    if (i < front.size()) bus.push_back(front[i++]);
    if (j < rear.size()) bus.push_back(rear[j++]);
  }
  for (const std::uint32_t offset : {0x000u, 0x100u}) {
    Fixture fixture;
    fixture.script = bus;
    Result<std::unique_ptr<RadarSource>> source = fixture.Open(offset);
    ASSERT_TRUE(source.ok()) << source.error().ToString();
    const std::vector<RadarFrame> frames = Drain(**source);
    ASSERT_EQ(frames.size(), 10u) << offset;
    for (std::size_t k = 0; k < frames.size(); ++k) EXPECT_EQ(frames[k].frame_number, k);
    const SourceHealth health = (*source)->Health();
    EXPECT_EQ(health.errors.count("sequence_errors"), 0u);
    EXPECT_EQ(health.errors.count("interrupted_packets"), 0u);
  }
}

TEST(LiveCanRadarSourceTest, ATransportThatCannotOpenIsAClearError) {
  CanRadarSourceOptions options;
  options.description = "can radcal9";
  options.open_transport = []() -> Result<std::unique_ptr<can::CanTransport>> {
    return Error{ErrorCode::kNotFound, "no interface radcal9"};
  };
  Result<std::unique_ptr<RadarSource>> source = OpenCanRadarSource(std::move(options));
  ASSERT_FALSE(source.ok());
  EXPECT_EQ(source.error().code, ErrorCode::kNotFound);
  EXPECT_EQ(source.error().message, "can radcal9: no interface radcal9");
}

TEST(LiveCanRadarSourceTest, AFailedTransportIsReopenedAndCounted) {
  // The first transport fails after one packet; the reopened one delivers the rest.
  const std::vector<Received> script = Script(4, 0, 100, 0, false);
  std::vector<can::FakeCanTransport::Step> first, second;
  std::size_t split = 0;
  while (split < script.size() &&
         (split == 0 || script[split].record.frame.id != script[0].record.frame.id)) {
    first.push_back(can::FakeCanTransport::Frame(script[split++].record));
  }
  first.push_back(can::FakeCanTransport::Fail(Error{ErrorCode::kIoError, "can0 went down"}));
  for (std::size_t k = split; k < script.size(); ++k) {
    second.push_back(can::FakeCanTransport::Frame(script[k].record));
  }
  auto opens = std::make_shared<int>(0);
  CanRadarSourceOptions options;
  options.description = "fake can0";
  options.realtime_stamps = false;
  options.initial_backoff = milliseconds(1);
  options.max_backoff = milliseconds(1);
  options.open_transport = [opens, first, second]() -> Result<std::unique_ptr<can::CanTransport>> {
    ++*opens;
    if (*opens == 2) return Error{ErrorCode::kNotFound, "can0 is not back yet"};
    return std::unique_ptr<can::CanTransport>(
        std::make_unique<can::FakeCanTransport>(*opens == 1 ? first : second));
  };
  Result<std::unique_ptr<RadarSource>> source = OpenCanRadarSource(std::move(options));
  ASSERT_TRUE(source.ok()) << source.error().ToString();
  const std::vector<RadarFrame> frames = Drain(**source);
  ASSERT_EQ(frames.size(), 4u);
  const SourceHealth health = (*source)->Health();
  EXPECT_EQ(health.errors.at("transport_errors"), 1u);
  EXPECT_EQ(health.errors.at("open_failures"), 1u);
  EXPECT_EQ(*opens, 3);
}

}  // namespace
}  // namespace radcal::sources
