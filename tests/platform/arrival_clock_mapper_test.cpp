// ArrivalClockMapper on synthetic clocks: a source clock at a huge offset and a rate that differs
// by tens of ppm, arrivals late by a fixed latency plus random jitter. The mapped stamps must land
// within the jitter floor of the truth, never after their arrival, and survive clock steps.
#include "radcal/platform/arrival_clock_mapper.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "radcal/platform/lower_envelope.hpp"

namespace radcal::platform {
namespace {

using std::chrono::milliseconds;

constexpr std::int64_t kMs = 1'000'000;

TEST(LowerEnvelopeLineTest, LiesUnderEveryPointAndTouchesTheHull) {
  const std::vector<double> x = {0, 1, 2, 3, 4, 5};
  const std::vector<double> y = {3.0, 1.5, 4.0, 2.5, 9.0, 3.5};  // base line 1 + 0.5 x, and late
  const std::optional<EnvelopeLine> line = LowerEnvelopeLine(x, y);
  ASSERT_TRUE(line.has_value());
  for (std::size_t i = 0; i < x.size(); ++i) EXPECT_LE(line->At(x[i]), y[i] + 1e-12) << i;
  EXPECT_NEAR(line->slope, 0.5, 1e-12);
  EXPECT_NEAR(line->intercept, 1.0, 1e-12);
}

TEST(LowerEnvelopeLineTest, NeedsTwoDistinctPoints) {
  EXPECT_FALSE(LowerEnvelopeLine(std::vector<double>{1.0}, std::vector<double>{2.0}));
}

struct SyntheticSource {
  std::int64_t source_offset_ns = 1'700'000'000LL * 1'000'000'000LL;  // an epoch wall clock
  double rate_error = 40e-6;                                          // 40 ppm fast
  std::int64_t latency_ns = 3 * kMs;
  double jitter_mean_ms = 4.0;

  // Truth on the host's monotonic clock, its stamp on the source clock, and its arrival.
  Timestamp Stamp(Timestamp truth) const {
    return Timestamp(truth.ns() + source_offset_ns +
                     std::llround(static_cast<double>(truth.ns()) * rate_error));
  }
};

TEST(ArrivalClockMapperTest, MapsWithinTheJitterFloorOfTheTruth) {
  const SyntheticSource source;
  ArrivalClockMapper mapper;
  std::mt19937 rng(7);
  std::exponential_distribution<double> jitter_ms(1.0 / source.jitter_mean_ms);
  double worst_raw_ms = 0;
  double worst_mapped_ms = 0;
  for (int i = 0; i < 6000; ++i) {  // 60 s at 100 Hz
    const Timestamp truth(1'000 * kMs + i * 10 * kMs);
    const Timestamp arrival(truth.ns() + source.latency_ns +
                            std::llround(jitter_ms(rng) * static_cast<double>(kMs)));
    const Timestamp mapped = mapper.Map(source.Stamp(truth), arrival);
    EXPECT_LE(mapped, arrival);
    if (i < 200) continue;  // the first two seconds fill the bins
    // The residual left for tau is the fixed latency; what remains of the jitter is its floor.
    const double residual_ms = static_cast<double>((mapped - truth).count()) / kMs - 3.0;
    worst_mapped_ms = std::max(worst_mapped_ms, std::abs(residual_ms));
    worst_raw_ms =
        std::max(worst_raw_ms, static_cast<double>((arrival - truth).count()) / kMs - 3.0);
  }
  EXPECT_LT(worst_mapped_ms, 0.3);
  EXPECT_GT(worst_raw_ms, 20.0);  // the arrivals alone are far worse
  EXPECT_EQ(mapper.restarts(), 0u);
}

TEST(ArrivalClockMapperTest, OneLateMessageIsOnlyLate) {
  ArrivalClockMapper mapper;
  const std::int64_t offset_ns = 5'000 * kMs;
  for (int i = 0; i < 500; ++i) {
    const Timestamp truth(i * 10 * kMs);
    const std::int64_t delay_ns = (i == 300 ? 2'000 : 1) * kMs;  // one message two seconds late
    const Timestamp mapped =
        mapper.Map(Timestamp(truth.ns() - offset_ns), Timestamp(truth.ns() + delay_ns));
    EXPECT_NEAR(static_cast<double>((mapped - truth).count()) / kMs, 1.0, 1e-3) << i;
  }
  EXPECT_EQ(mapper.restarts(), 0u);
  EXPECT_EQ(mapper.late_samples(), 1u);
}

TEST(ArrivalClockMapperTest, SourceClockStepsRestartTheFit) {
  ArrivalClockMapper mapper;
  std::int64_t offset_ns = 0;
  for (int i = 0; i < 3000; ++i) {
    if (i == 1000) offset_ns = 10'000 * kMs;   // the source clock jumps 10 s ahead
    if (i == 2000) offset_ns = -30'000 * kMs;  // then 40 s back: stamps go backwards
    const Timestamp truth(100'000 * kMs + i * 10 * kMs);
    const Timestamp arrival(truth.ns() + 2 * kMs);
    const Timestamp mapped = mapper.Map(Timestamp(truth.ns() + offset_ns), arrival);
    EXPECT_EQ((mapped - truth).count(), 2 * kMs) << i;
  }
  EXPECT_EQ(mapper.restarts(), 2u);
}

TEST(ArrivalClockMapperTest, AStepBackShorterThanTheMessageGapRestartsAfterLateSamples) {
  ArrivalClockMapperOptions options;
  ArrivalClockMapper mapper(options);
  std::int64_t offset_ns = 0;
  for (int i = 0; i < 60; ++i) {
    if (i == 30) offset_ns = -800 * kMs;  // 0.8 s back at 1 Hz: stamps still advance
    const Timestamp truth(i * 1'000 * kMs);
    const Timestamp arrival(truth.ns() + kMs);
    const Timestamp mapped = mapper.Map(Timestamp(truth.ns() + offset_ns), arrival);
    const bool noticing = i >= 30 && i < 30 + static_cast<int>(options.late_samples_to_restart) - 1;
    // While the step is only suspected, its samples map early by the step (never after arrival).
    EXPECT_EQ((mapped - truth).count(), noticing ? -799 * kMs : kMs) << i;
  }
  EXPECT_EQ(mapper.restarts(), 1u);
}

TEST(ArrivalClockMapperTest, OptionsAreChecked) {
  ArrivalClockMapperOptions options;
  options.bin_width = milliseconds(0);
  options.min_bins = 1;
  std::string why;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_NE(why.find("bin_width"), std::string::npos) << why;
  EXPECT_NE(why.find("min_bins"), std::string::npos) << why;
}

}  // namespace
}  // namespace radcal::platform
