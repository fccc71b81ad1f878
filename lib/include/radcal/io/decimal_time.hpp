// Decimal seconds as text <-> Timestamp, exactly.
//
// Text formats (TUM poses, radar CSV, candump logs) carry time as decimal seconds such as
// "1700000000.123456789". Going through double would lose the nanoseconds: at Unix-epoch scale
// (1.7e9 s) a double has a resolution of about 0.24 us, so "1700000000.123456789" would come back
// as ...123456716. These functions therefore convert digit by digit between the text and the int64
// nanosecond count of radcal::Timestamp, with no floating point anywhere.
//
// Accepted syntax (anything else is an error, never silently "fixed"):
//   [+|-] digits [ . digits ]
// - at least one digit before the point, and at least one after it if there is a point;
// - no leading or trailing whitespace, no exponent, no "nan"/"inf", no empty text;
// - up to 9 fractional digits (1 ns). Further digits are accepted only if they are all zero,
//   because then no information is lost; a nonzero 10th digit is an error rather than a rounding,
//   so that a file claiming more resolution than radcal keeps is noticed instead of altered;
// - the value must fit int64 nanoseconds (about +-292 years around the epoch).
// Formatting always writes exactly 9 fractional digits ("-0.500000000", "12.000000000"), so that
// format -> parse is the identity for every Timestamp and parse -> format is the identity for every
// canonical text.
#pragma once

#include <string>
#include <string_view>

#include "radcal/core/result.hpp"
#include "radcal/core/time.hpp"

namespace radcal::io {

/// Parses decimal seconds exactly (syntax above). The error message says what was expected and
/// quotes the text found; it carries no file or line, which the caller prepends.
Result<Timestamp> ParseDecimalSeconds(std::string_view text);

/// Formats a Timestamp as decimal seconds with exactly 9 fractional digits.
std::string FormatDecimalSeconds(Timestamp stamp);

/// Appends the same text to `out` (for writers that build large buffers).
void AppendDecimalSeconds(std::string& out, Timestamp stamp);

}  // namespace radcal::io
