#include "radcal/platform/clock.hpp"

#include <gtest/gtest.h>

#include <chrono>

namespace radcal::platform {
namespace {

using namespace std::chrono_literals;

TEST(ClockTest, AStampTakenOnTheRealtimeClockLandsAtTheSameInstantOnTheMonotonicClock) {
  const Timestamp before = MonotonicNow();
  const Timestamp mapped = RealtimeToMonotonic(RealtimeNow());
  const Timestamp after = MonotonicNow();
  // The realtime stamp was taken between `before` and `after`; only the reads inside the mapping
  // lie between, so the mapped instant cannot be far outside that interval.
  EXPECT_GE(mapped, before - 5ms);
  EXPECT_LE(mapped, after + 5ms);
}

TEST(ClockTest, SteadyClockIsTheMonotonicClock) {
  SteadyClock clock;
  const Timestamp before = MonotonicNow();
  const Timestamp steady = clock.Now();
  const Timestamp after = MonotonicNow();
  EXPECT_GE(steady, before);
  EXPECT_LE(steady, after);
}

TEST(ClockTest, ManualClockMovesOnlyWhenTold) {
  ManualClock clock(Timestamp(100));
  EXPECT_EQ(clock.Now(), Timestamp(100));
  clock.SleepUntil(Timestamp(50));  // in the past: no move
  EXPECT_EQ(clock.Now(), Timestamp(100));
  clock.SleepUntil(Timestamp(250));
  EXPECT_EQ(clock.Now(), Timestamp(250));
  clock.Advance(Duration(10));
  EXPECT_EQ(clock.Now(), Timestamp(260));
  ASSERT_EQ(clock.sleeps().size(), 2u);
  EXPECT_EQ(clock.sleeps()[0], Timestamp(50));
}

}  // namespace
}  // namespace radcal::platform
