#include "text_input.hpp"

#include <array>
#include <cassert>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <system_error>
#include <type_traits>

namespace radcal::io::internal {

Error ParseErrorAt(std::string_view source, std::size_t line, std::string_view message) {
  std::string text(source);
  text += ':';
  text += std::to_string(line);
  text += ": ";
  text += message;
  return Error{ErrorCode::kParseError, std::move(text)};
}

Result<std::ifstream> OpenForReading(const std::filesystem::path& path) {
  std::ifstream file(path, std::ios::binary);
  if (file.is_open()) return file;
  const int open_errno = errno;
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    return Error{ErrorCode::kNotFound, path.string() + ": no such file"};
  }
  return Error{ErrorCode::kIoError, path.string() + ": cannot open for reading: " +
                                        std::generic_category().message(open_errno)};
}

Error ReadErrorAfter(std::string_view source, std::size_t line) {
  return Error{ErrorCode::kIoError,
               std::string(source) + ": read error after line " + std::to_string(line)};
}

bool LineReader::Next(std::string_view* line) {
  if (!std::getline(in_, buffer_)) return false;
  ++line_number_;
  if (!buffer_.empty() && buffer_.back() == '\r') buffer_.pop_back();
  *line = buffer_;
  return true;
}

void SplitOnBlanks(std::string_view line, std::vector<std::string_view>* fields) {
  fields->clear();
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    if (i == line.size()) break;
    const std::size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
    fields->push_back(line.substr(start, i - start));
  }
}

void SplitOn(std::string_view line, char separator, std::vector<std::string_view>* fields) {
  fields->clear();
  std::size_t start = 0;
  while (true) {
    const std::size_t end = line.find(separator, start);
    if (end == std::string_view::npos) {
      fields->push_back(line.substr(start));
      return;
    }
    fields->push_back(line.substr(start, end - start));
    start = end + 1;
  }
}

std::string Quote(std::string_view text) {
  constexpr std::size_t kMaxShown = 40;
  std::string out = "'";
  if (text.size() > kMaxShown) {
    out += text.substr(0, kMaxShown);
    out += "...";
  } else {
    out += text;
  }
  out += '\'';
  return out;
}

namespace {

template <typename Float>
Result<Float> ParseFinite(std::string_view text, std::string_view what) {
  const auto fail = [&](std::string_view expected) {
    return Error{ErrorCode::kParseError,
                 std::string("expected ") + std::string(expected) + " for " + std::string(what) +
                     ", found " + (text.empty() ? std::string("an empty field") : Quote(text))};
  };
  // from_chars rejects a leading '+', which printf-style writers never emit but people type.
  std::string_view digits = text;
  const bool had_plus = !digits.empty() && digits.front() == '+';
  if (had_plus) digits.remove_prefix(1);
  if (digits.empty() || (had_plus && (digits.front() == '-' || digits.front() == '+'))) {
    return fail("a number");
  }
  Float value{};
  const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), value,
                                         std::chars_format::general);
  if (ec == std::errc::result_out_of_range) {
    return fail(std::is_same_v<Float, float> ? "a number within float range"
                                             : "a number within double range");
  }
  if (ec != std::errc() || end != digits.data() + digits.size()) return fail("a number");
  if (!std::isfinite(value)) return fail("a finite number");
  return value;
}

template <typename Float>
void AppendShortestImpl(std::string& out, Float value) {
  std::array<char, 64> buffer{};
  [[maybe_unused]] const auto [end, ec] =
      std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
  assert(ec == std::errc());  // 64 characters hold the shortest text of any double
  out.append(buffer.data(), end);
}

}  // namespace

Result<double> ParseFiniteDouble(std::string_view text, std::string_view what) {
  return ParseFinite<double>(text, what);
}

Result<float> ParseFiniteFloat(std::string_view text, std::string_view what) {
  return ParseFinite<float>(text, what);
}

Result<std::uint32_t> ParseUint32(std::string_view text, std::string_view what) {
  std::uint32_t value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (text.empty() || ec != std::errc() || end != text.data() + text.size()) {
    const bool out_of_range = ec == std::errc::result_out_of_range;
    return Error{ErrorCode::kParseError,
                 std::string("expected ") +
                     (out_of_range ? "an unsigned integer below 2^32" : "an unsigned integer") +
                     " for " + std::string(what) + ", found " +
                     (text.empty() ? std::string("an empty field") : Quote(text))};
  }
  return value;
}

void AppendShortest(std::string& out, double value) {
  AppendShortestImpl(out, value);
}
void AppendShortest(std::string& out, float value) {
  AppendShortestImpl(out, value);
}

}  // namespace radcal::io::internal
