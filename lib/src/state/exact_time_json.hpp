// Exact camera-clock times in the JSON of the state files.
//
// The state files carry time as decimal seconds, "time_s": 1700000012.500000001, a JSON number
// any reader takes. nlohmann::json (like most JSON libraries) would hold it as a double, which at
// Unix-epoch scale keeps only about 0.2 us. So the writer splices the text of
// io::FormatDecimalSeconds in as the object's first member, and the reader builds the document
// through nlohmann's SAX interface, which hands over each number's own text, keeps the text of
// that member and parses it with io::ParseDecimalSeconds. One pass over the text does both.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>

#include "radcal/core/result.hpp"
#include "radcal/core/time.hpp"

namespace radcal::state::internal {

/// The JSON text of `object` (an object without `key`) with `"<key>": <stamp>` as its first
/// member. `indent` as in nlohmann::json::dump: negative for one line. Strings that are no valid
/// UTF-8 get U+FFFD for their bad bytes instead of an exception.
std::string DumpWithTime(const nlohmann::json& object, std::string_view key, Timestamp stamp,
                         int indent);

struct JsonWithTime {
  nlohmann::json value;
  /// Set when the top-level object has the member: the number's text as written, or empty when
  /// the value is no number.
  std::optional<std::string> time_text;
};

/// Parses one JSON value, keeping the text of the top-level member `key`. The error (kParseError)
/// is nlohmann's description, with no source.
Result<JsonWithTime> ParseJsonWithTime(std::string_view text, std::string_view key);

/// The exact time of JsonWithTime::time_text. Errors (kParseError, no source): no such member,
/// not a number, or a number io::ParseDecimalSeconds refuses (an exponent, more than 9 decimals,
/// out of the int64 nanosecond range).
Result<Timestamp> TimeOf(const JsonWithTime& parsed, std::string_view key);

/// Whether `text` is one complete JSON value.
bool IsJsonText(std::string_view text);

}  // namespace radcal::state::internal
