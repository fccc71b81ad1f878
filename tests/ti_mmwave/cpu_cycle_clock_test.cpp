#include "radcal/ti_mmwave/cpu_cycle_clock.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "radcal/ti_mmwave/frame_packet.hpp"
#include "radcal/ti_mmwave/host_timestamped_chunks.hpp"
#include "ti_mmwave_test_support.hpp"

namespace radcal::ti_mmwave {
namespace {

using io::HostTimestampedChunkReader;

struct Errors {
  double raw_rms_ms;
  double refined_rms_ms;
  double refined_max_ms;
};

/// Frames every 100 ms; the counter runs 40 ppm fast at 200 MHz and starts just before a wrap;
/// host stamps are late by a fixed 2 ms plus exponential jitter (mean 4 ms) and, for 5 % of the
/// frames, a 30-80 ms stall. Errors are measured against the true arrival (fixed latency
/// included) after the warm-up.
Errors Simulate(std::uint32_t seed, const std::vector<std::size_t>& dropped = {}) {
  std::mt19937 rng(seed);
  std::exponential_distribution<double> jitter_ms(1.0 / 4.0);
  std::uniform_real_distribution<double> stall_ms(30, 80);
  std::uniform_real_distribution<double> unit(0, 1);
  CpuCycleClockOptions options;
  CpuCycleClock clock(options);
  const double rate = 200e6 * (1 + 40e-6);
  const std::uint64_t start_cycles = 0xFFFFFFFFULL - 3'000'000'000ULL;
  double raw2 = 0, refined2 = 0, refined_max = 0;
  std::size_t n = 0;
  for (std::size_t k = 0; k < 3000; ++k) {
    if (std::find(dropped.begin(), dropped.end(), k) != dropped.end()) continue;
    const double true_s = 1000.0 + 0.1 * static_cast<double>(k);
    const auto cycles = static_cast<std::uint32_t>(
        start_cycles +
        static_cast<std::uint64_t>(std::llround(rate * 0.1 * static_cast<double>(k))));
    const Timestamp truth = Timestamp::FromSeconds(true_s + 0.002);
    double late_ms = jitter_ms(rng);
    if (unit(rng) < 0.05) late_ms += stall_ms(rng);
    const Timestamp host = truth + DurationFromSeconds(late_ms * 1e-3);
    const Timestamp refined = clock.Refine(cycles, host);
    if (k < 2 * options.window) continue;
    const double raw_ms = ToSeconds(host - truth) * 1e3;
    const double refined_ms = ToSeconds(refined - truth) * 1e3;
    raw2 += raw_ms * raw_ms;
    refined2 += refined_ms * refined_ms;
    refined_max = std::max(refined_max, std::abs(refined_ms));
    ++n;
  }
  EXPECT_EQ(clock.restarts(), 0U);
  EXPECT_TRUE(clock.cycles_per_second().has_value());
  // The rate comes from two lower-hull vertices a few seconds apart, each within about
  // mean jitter / N = 4 ms / 128 = 0.03 ms of the true line: ~1e-5 relative, 5e-5 leaves 5x.
  if (clock.cycles_per_second()) {
    EXPECT_NEAR(*clock.cycles_per_second() / rate, 1.0, 5e-5);
  }
  const auto count = static_cast<double>(n);
  return {std::sqrt(raw2 / count), std::sqrt(refined2 / count), refined_max};
}

TEST(CpuCycleClock, RemovesHostJitterAcrossCounterWraps) {
  const Errors errors = Simulate(1);
  std::printf("host jitter RMS %.3f ms -> refined RMS %.3f ms (max %.3f ms)\n", errors.raw_rms_ms,
              errors.refined_rms_ms, errors.refined_max_ms);
  // The hull vertices sit ~0.03 ms (mean jitter / N) above the true line; extrapolating the edge
  // from the window's middle to its end (6.4 s) with a ~1e-5 slope error adds ~0.06 ms. 0.3 ms RMS
  // and 1 ms worst case are a few times that, and 50x below the host error.
  EXPECT_GT(errors.raw_rms_ms, 7.0);
  EXPECT_LT(errors.refined_rms_ms, 0.3);
  EXPECT_LT(errors.refined_max_ms, 1.0);
}

TEST(CpuCycleClock, UnwrapsAcrossLostFramesLongerThanAWrap) {
  // 300 frames (30 s) lost: more than one 21.5 s wrap of the counter.
  std::vector<std::size_t> dropped;
  for (std::size_t k = 1000; k < 1300; ++k) dropped.push_back(k);
  const Errors errors = Simulate(2, dropped);
  EXPECT_LT(errors.refined_rms_ms, 0.3);
}

TEST(CpuCycleClock, RestartsWhenTheSensorResets) {
  CpuCycleClock clock;
  for (int k = 0; k < 50; ++k) {
    clock.Refine(static_cast<std::uint32_t>(k * 20'000'000), Timestamp(k * 100'000'000LL));
  }
  // Counter back near zero 100 ms later: a reboot, not 21 s of counting.
  const Timestamp host(50 * 100'000'000LL);
  EXPECT_EQ(clock.Refine(1000, host), host);
  EXPECT_EQ(clock.restarts(), 1U);
  EXPECT_FALSE(clock.cycles_per_second().has_value());
}

TEST(CpuCycleClock, ReturnsHostTimeDuringWarmUp) {
  CpuCycleClockOptions options;
  options.min_samples = 5;
  CpuCycleClock clock(options);
  for (int k = 0; k < 4; ++k) {
    const Timestamp host(k * 100'000'000LL + (k % 2) * 3'000'000);
    EXPECT_EQ(clock.Refine(static_cast<std::uint32_t>(k * 20'000'000), host), host);
  }
}

TEST(CpuCycleClock, Awr1843CaptureCounterRunsAt200MHz) {
  RADCAL_SKIP_WITHOUT_TEST_DATA();
  Result<HostTimestampedChunkReader> reader = HostTimestampedChunkReader::Open(
      testing::CapturePath("awr1843_sdk3.6_host_timestamped_chunks.bin"));
  ASSERT_TRUE(reader.ok());
  UartDecoderOptions options;
  options.refine_stamps = true;
  std::vector<UartFrame> frames;
  UartFrameDecoder decoder(options, [&frames](UartFrame&& f) { frames.push_back(std::move(f)); });
  ASSERT_TRUE(ReplayHostTimestampedChunks(*reader, decoder).ok());
  ASSERT_EQ(frames.size(), 63U);
  CpuCycleClock clock;
  double max_shift_ms = 0;
  for (const UartFrame& frame : frames) {
    const Timestamp refined = clock.Refine(frame.time_cpu_cycles, frame.arrival);
    EXPECT_EQ(refined, frame.frame.stamp);  // the decoder uses the same clock
    EXPECT_LE(refined, frame.arrival);      // never later than the host saw the bytes
    max_shift_ms = std::max(max_shift_ms, ToSeconds(frame.arrival - refined) * 1e3);
  }
  EXPECT_EQ(clock.restarts(), 0U);
  ASSERT_TRUE(clock.cycles_per_second().has_value());
  std::printf("AWR1843 capture: counter %.4f MHz, largest correction %.1f ms\n",
              *clock.cycles_per_second() * 1e-6, max_shift_ms);
  // A 200 MHz crystal is within 100 ppm; 63 frames over 29 s with ~10 ms host jitter pin the rate
  // to ~1e-3, so 1 % is a loose but meaningful bound (a 600 MHz DSP counter would fail it).
  EXPECT_NEAR(*clock.cycles_per_second(), 200e6, 2e6);
}

TEST(CpuCycleClockOptions, Validation) {
  std::string error;
  EXPECT_TRUE(CpuCycleClockOptions{}.IsValid(&error));
  CpuCycleClockOptions options;
  options.window = 4;
  EXPECT_FALSE(options.IsValid(&error));
  options = {};
  options.nominal_cycles_per_second = 0;
  EXPECT_FALSE(options.IsValid(&error));
}

}  // namespace
}  // namespace radcal::ti_mmwave
