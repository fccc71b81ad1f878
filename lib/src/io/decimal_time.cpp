#include "radcal/io/decimal_time.hpp"

#include <cstdint>
#include <limits>

#include "text_input.hpp"

namespace radcal::io {

namespace {

constexpr std::uint64_t kNsPerSecond = 1'000'000'000;
constexpr int kFractionalDigits = 9;

bool IsDigit(char c) {
  return c >= '0' && c <= '9';
}

Error SyntaxError(std::string_view text, std::string_view expected) {
  return Error{ErrorCode::kParseError,
               "expected " + std::string(expected) + ", found " +
                   (text.empty() ? std::string("an empty field") : internal::Quote(text))};
}

}  // namespace

Result<Timestamp> ParseDecimalSeconds(std::string_view text) {
  constexpr std::string_view kSyntax =
      "decimal seconds like 1700000000.123456789 (optional sign, digits, optional point and up to "
      "9 fractional digits, no exponent)";
  std::size_t i = 0;
  bool negative = false;
  if (i < text.size() && (text[i] == '+' || text[i] == '-')) {
    negative = text[i] == '-';
    ++i;
  }
  // The magnitude is accumulated in unsigned 64 bit, which holds 2^63 (the magnitude of INT64_MIN).
  constexpr std::uint64_t kMaxMagnitude =
      static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()) + 1;
  const auto range_error = [&] {
    return SyntaxError(text, "seconds within the int64 nanosecond range (about +-9.22e9 s)");
  };
  const std::size_t integer_start = i;
  std::uint64_t seconds = 0;
  for (; i < text.size() && IsDigit(text[i]); ++i) {
    const auto digit = static_cast<std::uint64_t>(text[i] - '0');
    if (seconds > (kMaxMagnitude / kNsPerSecond)) return range_error();
    seconds = seconds * 10 + digit;
  }
  if (i == integer_start) return SyntaxError(text, kSyntax);
  if (seconds > kMaxMagnitude / kNsPerSecond) return range_error();

  std::uint64_t fraction_ns = 0;
  if (i < text.size() && text[i] == '.') {
    ++i;
    const std::size_t fraction_start = i;
    std::uint64_t scale = kNsPerSecond / 10;
    for (; i < text.size() && IsDigit(text[i]); ++i) {
      const auto digit = static_cast<std::uint64_t>(text[i] - '0');
      if (i - fraction_start < kFractionalDigits) {
        fraction_ns += digit * scale;
        scale /= 10;
      } else if (digit != 0) {
        return SyntaxError(text,
                           "at most 9 fractional digits (radcal keeps 1 ns; more digits are "
                           "accepted only if they are zeros)");
      }
    }
    if (i == fraction_start) return SyntaxError(text, kSyntax);
  }
  if (i != text.size()) return SyntaxError(text, kSyntax);

  // seconds <= 9223372036 here, so seconds * 1e9 + fraction_ns < 2^64 cannot wrap.
  const std::uint64_t magnitude = seconds * kNsPerSecond + fraction_ns;
  if (magnitude > kMaxMagnitude || (!negative && magnitude == kMaxMagnitude)) return range_error();
  if (negative) {
    // Negate in unsigned arithmetic so that 2^63 maps to INT64_MIN without overflow.
    return Timestamp(static_cast<std::int64_t>(~magnitude + 1));
  }
  return Timestamp(static_cast<std::int64_t>(magnitude));
}

void AppendDecimalSeconds(std::string& out, Timestamp stamp) {
  const std::int64_t ns = stamp.ns();
  // Unsigned magnitude so that INT64_MIN is formatted without overflow.
  const std::uint64_t magnitude =
      ns < 0 ? ~static_cast<std::uint64_t>(ns) + 1 : static_cast<std::uint64_t>(ns);
  if (ns < 0) out += '-';
  out += std::to_string(magnitude / kNsPerSecond);
  out += '.';
  std::uint64_t fraction = magnitude % kNsPerSecond;
  char digits[kFractionalDigits];
  for (int d = kFractionalDigits - 1; d >= 0; --d) {
    digits[d] = static_cast<char>('0' + fraction % 10);
    fraction /= 10;
  }
  out.append(digits, kFractionalDigits);
}

std::string FormatDecimalSeconds(Timestamp stamp) {
  std::string out;
  AppendDecimalSeconds(out, stamp);
  return out;
}

}  // namespace radcal::io
