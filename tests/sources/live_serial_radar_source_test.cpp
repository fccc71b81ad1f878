// The live serial radar source on a pseudo-terminal: an encoded TI frame stream with garbage
// between the frames is written into the pty master at the real line rate (921600 Bd, 92160 bytes
// a second, paced in real time one millisecond's worth at a time). Every frame must reach the
// consumer stamped on host CLOCK_MONOTONIC within a few milliseconds of when its first byte was
// written, and every garbage byte must be counted and skipped.
#include <gtest/gtest.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <random>
#include <vector>

#include "../serial/pseudo_terminal.hpp"
#include "radcal/platform/clock.hpp"
#include "radcal/sources/live_radar_sources.hpp"
#include "radcal/ti_mmwave/frame_packet.hpp"

namespace radcal::sources {
namespace {

constexpr std::int64_t kMs = 1'000'000;
constexpr std::uint32_t kBaud = 921600;
constexpr std::size_t kBytesPerMs = kBaud / 10 / 1000;  // 8N1: 92 bytes a millisecond

RadarFrame MakeFrame(std::uint32_t number, std::mt19937& rng) {
  std::uniform_real_distribution<float> coordinate(-10.0f, 10.0f);
  RadarFrame frame;
  frame.frame_number = number;
  for (int i = 0; i < 60; ++i) {
    RadarPoint point;
    point.x_m = coordinate(rng);
    point.y_m = 10.0f + coordinate(rng);
    point.doppler_mps = coordinate(rng) * 0.1f;
    point.snr_db = 20.0f;
    frame.points.push_back(point);
  }
  return frame;
}

void SleepUntil(Timestamp deadline) {
  timespec ts{};
  ts.tv_sec = deadline.ns() / 1'000'000'000;
  ts.tv_nsec = deadline.ns() % 1'000'000'000;
  while (::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

/// Writes all of `bytes` to the non-blocking master; false if the pty stays full.
bool WriteAll(int fd, const std::uint8_t* bytes, std::size_t size) {
  for (int attempts = 0; size > 0 && attempts < 1000; ++attempts) {
    const ssize_t n = ::write(fd, bytes, size);
    if (n > 0) {
      bytes += n;
      size -= static_cast<std::size_t>(n);
    } else if (n < 0 && errno != EAGAIN && errno != EINTR) {
      return false;
    } else {
      ::usleep(100);
    }
  }
  return size == 0;
}

TEST(LiveSerialRadarSourceTest, FramesAtTheLineRateReachTheConsumerWithTheirWriteTimes) {
  serial::testing::PseudoTerminal pty;
  ASSERT_TRUE(pty.ok());
  SerialRadarSourceOptions options;
  options.serial.device_path = pty.slave_path();
  options.serial.port.baud_rate = kBaud;
  options.decoder.baud_rate = kBaud;
  Result<std::unique_ptr<RadarSource>> source = OpenSerialRadarSource(options);
  ASSERT_TRUE(source.ok()) << source.error().ToString();

  // 30 frames at 10 Hz, each after a run of garbage; the line is idle between them. Each frame's
  // bytes go out one millisecond's worth (92 bytes) per millisecond, as a UART delivers them.
  constexpr std::uint32_t kFrames = 30;
  const double byte_ns = 1e9 * 10.0 / kBaud;
  std::mt19937 rng(3);
  std::uint64_t garbage_bytes = 0;
  // The bytes were on the line between these two instants (the writer may be preempted around
  // its write()).
  std::vector<Timestamp> written_before(kFrames);
  std::vector<Timestamp> truth(kFrames);
  const Timestamp start = platform::MonotonicNow() + Duration(100 * kMs);  // the port is open
  for (std::uint32_t k = 0; k < kFrames; ++k) {
    std::vector<std::uint8_t> piece = serial::testing::RandomBytes(37 + 11 * (k % 5), rng);
    const std::size_t frame_offset = piece.size();
    garbage_bytes += piece.size();
    const std::vector<std::uint8_t> packet = ti_mmwave::EncodeFramePacket(MakeFrame(k, rng));
    piece.insert(piece.end(), packet.begin(), packet.end());
    const Timestamp piece_due = start + Duration(static_cast<std::int64_t>(k) * 100 * kMs);
    for (std::size_t offset = 0; offset < piece.size(); offset += kBytesPerMs) {
      SleepUntil(piece_due + Duration(static_cast<std::int64_t>(offset / kBytesPerMs) * kMs));
      const std::size_t size = std::min(kBytesPerMs, piece.size() - offset);
      const Timestamp before = platform::MonotonicNow();
      ASSERT_TRUE(WriteAll(pty.master(), piece.data() + offset, size));
      const Timestamp after = platform::MonotonicNow();
      if (frame_offset >= offset && frame_offset < offset + size) {
        // Within its chunk, the frame's first byte follows at the line rate.
        const Duration line(std::llround(static_cast<double>(frame_offset - offset) * byte_ns));
        written_before[k] = before + line;
        truth[k] = after + line;
      }
    }
  }

  std::vector<RadarFrame> frames;
  RadarFrame frame;
  while (frames.size() < kFrames &&
         (*source)->Next(std::chrono::seconds(2), &frame) == NextResult::kItem) {
    frames.push_back(frame);
  }
  ASSERT_EQ(frames.size(), kFrames);
  std::vector<double> errors_ms;
  for (std::uint32_t k = 0; k < kFrames; ++k) {
    EXPECT_EQ(frames[k].frame_number, k);
    EXPECT_EQ(frames[k].points.size(), 60u);
    // Never before the byte was written; late only by the reader's wake-up.
    EXPECT_GE(frames[k].stamp, written_before[k]) << k;
    const double error_ms = static_cast<double>((frames[k].stamp - truth[k]).count()) / kMs;
    errors_ms.push_back(error_ms);
    EXPECT_LT(error_ms, 10.0) << k;  // a loaded machine may take a scheduler tick or two
  }
  // Typically the reader wakes within tens of microseconds of the write.
  std::sort(errors_ms.begin(), errors_ms.end());
  EXPECT_LT(errors_ms[kFrames / 2], 0.5);

  // Every garbage byte was counted and skipped; nothing else went wrong.
  const SourceHealth health = (*source)->Health();
  EXPECT_EQ(health.errors.at("garbage_bytes"), garbage_bytes);
  EXPECT_EQ(health.errors.at("resyncs"), kFrames);
  EXPECT_EQ(health.errors.count("truncated_frames"), 0u);
  EXPECT_EQ(health.errors.count("malformed_frames"), 0u);
  EXPECT_EQ(health.description, "serial " + pty.slave_path() + " at 921600 Bd");
}

TEST(LiveSerialRadarSourceTest, AMissingDeviceIsAClearErrorAtStart) {
  SerialRadarSourceOptions options;
  options.serial.device_path = "/dev/radcal-no-such-radar";
  Result<std::unique_ptr<RadarSource>> source = OpenSerialRadarSource(options);
  ASSERT_FALSE(source.ok());
  EXPECT_NE(source.error().message.find("serial /dev/radcal-no-such-radar: "), std::string::npos)
      << source.error().ToString();
}

}  // namespace
}  // namespace radcal::sources
