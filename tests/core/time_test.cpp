#include "radcal/core/time.hpp"

#include <gtest/gtest.h>

#include "radcal/core/result.hpp"

namespace radcal {
namespace {

using namespace std::chrono_literals;

TEST(Timestamp, SecondsRoundTripKeepsNanosecondsAtUnixEpochScale) {
  const Timestamp t(1'700'000'000'123'456'789);
  EXPECT_EQ(Timestamp::FromSeconds(1.5).ns(), 1'500'000'000);
  EXPECT_EQ(Timestamp::FromSeconds(-0.25).ns(), -250'000'000);
  // A double holds ~16 significant digits: at epoch scale the round trip is exact to < 1 us.
  EXPECT_NEAR(static_cast<double>(Timestamp::FromSeconds(t.seconds()).ns() - t.ns()), 0.0, 1e3);
}

TEST(Timestamp, ArithmeticWithDurations) {
  Timestamp t(1000);
  t += 20ms;
  EXPECT_EQ(t.ns(), 20'001'000);
  EXPECT_EQ((t - Timestamp(1000)), 20ms);
  EXPECT_LT(Timestamp(1), Timestamp(2));
  EXPECT_DOUBLE_EQ(ToSeconds(1500ms), 1.5);
  EXPECT_EQ(DurationFromSeconds(0.05), 50ms);
}

TEST(Result, CarriesValueOrErrorWithContext) {
  Result<int> good(3);
  ASSERT_TRUE(good.ok());
  EXPECT_EQ(*good, 3);
  Result<int> bad(Error{ErrorCode::kParseError, "f.txt:2: expected 8 fields, got 7"});
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().ToString(), "parse error: f.txt:2: expected 8 fields, got 7");
  Status s = Status::Ok();
  EXPECT_TRUE(s.ok());
}

}  // namespace
}  // namespace radcal
