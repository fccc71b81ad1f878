// Shared pieces of radcal's text readers: opening files with a precise error, reading lines with
// their 1-based numbers, splitting fields, and parsing numbers strictly (std::from_chars: no
// locale, no leading blanks, the whole field must be consumed).
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <istream>
#include <string>
#include <string_view>
#include <vector>

#include "radcal/core/result.hpp"

namespace radcal::io::internal {

/// "source:line: message" as a kParseError.
Error ParseErrorAt(std::string_view source, std::size_t line, std::string_view message);

/// Opens `path` for reading in binary mode (no newline translation).
/// kNotFound if it does not exist, kIoError otherwise.
Result<std::ifstream> OpenForReading(const std::filesystem::path& path);

/// kIoError "source: read error after line N".
Error ReadErrorAfter(std::string_view source, std::size_t line);

/// Reads a stream line by line. A final line without '\n' is returned like the others; one
/// trailing '\r' is removed.
class LineReader {
 public:
  explicit LineReader(std::istream& in) : in_(in) {}

  /// False at the end of input or on a read error (then failed() is true).
  bool Next(std::string_view* line);
  std::size_t line_number() const { return line_number_; }
  bool failed() const { return in_.bad(); }

 private:
  std::istream& in_;
  std::string buffer_;
  std::size_t line_number_ = 0;
};

/// Splits at runs of spaces and tabs; leading and trailing blanks produce no field.
void SplitOnBlanks(std::string_view line, std::vector<std::string_view>* fields);

/// Splits at every `separator`; "a,,b" has an empty middle field.
void SplitOn(std::string_view line, char separator, std::vector<std::string_view>* fields);

/// Text quoted for messages: 'abc', shortened to 40 characters.
std::string Quote(std::string_view text);

/// A finite double; the message names `what` ("expected a finite number for tx, found 'nan'").
Result<double> ParseFiniteDouble(std::string_view text, std::string_view what);

/// A finite float (correctly rounded from the decimal text).
Result<float> ParseFiniteFloat(std::string_view text, std::string_view what);

/// A decimal uint32 without sign.
Result<std::uint32_t> ParseUint32(std::string_view text, std::string_view what);

/// Shortest round-trip text of a double / float (std::to_chars), appended to `out`.
void AppendShortest(std::string& out, double value);
void AppendShortest(std::string& out, float value);

}  // namespace radcal::io::internal
