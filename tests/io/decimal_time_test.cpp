#include "radcal/io/decimal_time.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <limits>
#include <random>
#include <string>

namespace radcal::io {
namespace {

struct ValidCase {
  const char* text;
  std::int64_t ns;
};

TEST(ParseDecimalSeconds, AcceptsExactDecimalText) {
  const ValidCase cases[] = {
      {"1700000000.123456789", 1'700'000'000'123'456'789},
      {"0", 0},
      {"0.0", 0},
      {"-0", 0},
      {"12", 12'000'000'000},
      {"1.5", 1'500'000'000},
      {"+1.25", 1'250'000'000},
      {"-0.5", -500'000'000},
      {"0.000000001", 1},
      {"-0.000000001", -1},
      {"007.000000000", 7'000'000'000},
      {"1436509052.249713", 1'436'509'052'249'713'000},
      // Digits beyond the 9th are accepted when they are zeros: nothing is lost.
      {"1.1234567890000", 1'123'456'789},
      {"9223372036.854775807", std::numeric_limits<std::int64_t>::max()},
      {"-9223372036.854775808", std::numeric_limits<std::int64_t>::min()},
  };
  for (const ValidCase& c : cases) {
    const Result<Timestamp> parsed = ParseDecimalSeconds(c.text);
    ASSERT_TRUE(parsed.ok()) << c.text << ": " << parsed.error().message;
    EXPECT_EQ(parsed->ns(), c.ns) << c.text;
  }
}

TEST(ParseDecimalSeconds, IsExactWhereDoubleIsNot) {
  // The reason for digit-by-digit parsing: at epoch scale a double is 0.24 us coarse.
  constexpr std::int64_t kExact = 1'700'000'000'123'456'789;
  EXPECT_NE(Timestamp::FromSeconds(1700000000.123456789).ns(), kExact);
  EXPECT_EQ(ParseDecimalSeconds("1700000000.123456789")->ns(), kExact);
}

TEST(ParseDecimalSeconds, RejectsEverythingElseWithAPreciseMessage) {
  const std::string syntax =
      "expected decimal seconds like 1700000000.123456789 (optional sign, digits, optional point "
      "and up to 9 fractional digits, no exponent), found ";
  const std::string range =
      "expected seconds within the int64 nanosecond range (about +-9.22e9 s), found ";
  const std::string too_fine =
      "expected at most 9 fractional digits (radcal keeps 1 ns; more digits are accepted only if "
      "they are zeros), found ";
  const struct {
    const char* text;
    std::string message;
  } cases[] = {
      {"", syntax + "an empty field"},
      {"1e9", syntax + "'1e9'"},
      {"1.5e3", syntax + "'1.5e3'"},
      {"1.5E3", syntax + "'1.5E3'"},
      {"nan", syntax + "'nan'"},
      {"NaN", syntax + "'NaN'"},
      {"inf", syntax + "'inf'"},
      {"-inf", syntax + "'-inf'"},
      {"-", syntax + "'-'"},
      {"+", syntax + "'+'"},
      {"--1", syntax + "'--1'"},
      {".5", syntax + "'.5'"},
      {"5.", syntax + "'5.'"},
      {"1.2.3", syntax + "'1.2.3'"},
      {" 1.5", syntax + "' 1.5'"},
      {"1.5 ", syntax + "'1.5 '"},
      {"1,5", syntax + "'1,5'"},
      {"0x10", syntax + "'0x10'"},
      {"1_000", syntax + "'1_000'"},
      {"1.1234567891", too_fine + "'1.1234567891'"},
      {"0.0000000005", too_fine + "'0.0000000005'"},
      {"9223372036.854775808", range + "'9223372036.854775808'"},
      {"-9223372036.854775809", range + "'-9223372036.854775809'"},
      {"9223372037", range + "'9223372037'"},
      {"99999999999999999999999", range + "'99999999999999999999999'"},
  };
  for (const auto& c : cases) {
    const Result<Timestamp> parsed = ParseDecimalSeconds(c.text);
    ASSERT_FALSE(parsed.ok()) << "accepted '" << c.text << "' as " << parsed->ns();
    EXPECT_EQ(parsed.error().code, ErrorCode::kParseError);
    EXPECT_EQ(parsed.error().message, c.message);
  }
}

TEST(FormatDecimalSeconds, WritesNineFractionalDigits) {
  EXPECT_EQ(FormatDecimalSeconds(Timestamp(0)), "0.000000000");
  EXPECT_EQ(FormatDecimalSeconds(Timestamp(1)), "0.000000001");
  EXPECT_EQ(FormatDecimalSeconds(Timestamp(-1)), "-0.000000001");
  EXPECT_EQ(FormatDecimalSeconds(Timestamp(-500'000'000)), "-0.500000000");
  EXPECT_EQ(FormatDecimalSeconds(Timestamp(12'000'000'000)), "12.000000000");
  EXPECT_EQ(FormatDecimalSeconds(Timestamp(1'700'000'000'123'456'789)), "1700000000.123456789");
  EXPECT_EQ(FormatDecimalSeconds(Timestamp(std::numeric_limits<std::int64_t>::max())),
            "9223372036.854775807");
  EXPECT_EQ(FormatDecimalSeconds(Timestamp(std::numeric_limits<std::int64_t>::min())),
            "-9223372036.854775808");
  std::string out = "t=";
  AppendDecimalSeconds(out, Timestamp(1'500'000'000));
  EXPECT_EQ(out, "t=1.500000000");
}

TEST(DecimalSeconds, FormatThenParseIsTheIdentity) {
  std::mt19937_64 random(20240601);
  std::uniform_int_distribution<std::int64_t> any_ns(std::numeric_limits<std::int64_t>::min(),
                                                     std::numeric_limits<std::int64_t>::max());
  // Epoch-scale stamps, where double-based code fails, and the whole int64 range.
  std::uniform_int_distribution<std::int64_t> epoch_ns(1'600'000'000'000'000'000,
                                                       1'800'000'000'000'000'000);
  for (int i = 0; i < 20000; ++i) {
    const Timestamp stamp(i % 2 == 0 ? any_ns(random) : epoch_ns(random));
    const std::string text = FormatDecimalSeconds(stamp);
    const Result<Timestamp> parsed = ParseDecimalSeconds(text);
    ASSERT_TRUE(parsed.ok()) << text << ": " << parsed.error().message;
    ASSERT_EQ(parsed->ns(), stamp.ns()) << text;
  }
}

}  // namespace
}  // namespace radcal::io
