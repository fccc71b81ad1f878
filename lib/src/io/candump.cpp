#include "radcal/io/candump.hpp"

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <memory>
#include <utility>

#include "radcal/io/atomic_file.hpp"
#include "radcal/io/decimal_time.hpp"
#include "text_input.hpp"

namespace radcal::io {

namespace {

// Interface names the reader accepts are exactly those the writer can write back: printable
// ASCII without blanks (a control byte would split or corrupt the log line).
bool IsPrintableName(std::string_view name) {
  return std::all_of(name.begin(), name.end(), [](char c) { return c > ' ' && c < 0x7F; });
}

constexpr std::string_view kUpperHex = "0123456789ABCDEF";
constexpr std::size_t kMaxInterfaceNameLength = 15;  // IFNAMSIZ - 1
constexpr std::uint32_t kCanFlagBits = 0xC0000000U;  // CAN_EFF_FLAG | CAN_RTR_FLAG
constexpr std::size_t kCandumpFractionDigits = 6;

int HexValue(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

bool IsDigit(char c) {
  return c >= '0' && c <= '9';
}
bool IsBlank(char c) {
  return c == ' ' || c == '\t';
}

Error ParseError(std::string message) {
  return Error{ErrorCode::kParseError, std::move(message)};
}

void AppendHex(std::string& out, std::uint32_t value, int digits) {
  for (int shift = 4 * (digits - 1); shift >= 0; shift -= 4)
    out += kUpperHex[(value >> shift) & 0xF];
}

/// The "_<dlc>" suffix of a classic frame with 8 bytes (lib.c CC_DLC_DELIM).
Result<std::uint8_t> ParseRawDlc(std::string_view suffix) {
  if (suffix.size() == 2 && suffix[0] == '_') {
    const int dlc = HexValue(suffix[1]);
    if (dlc >= 9) return static_cast<std::uint8_t>(dlc);
  }
  return ParseError("expected a raw DLC '_9'..'_F' after 8 bytes, found " +
                    internal::Quote(suffix));
}

}  // namespace

Result<CanFrame> ParseCanFrameText(std::string_view text) {
  CanFrame frame;
  const std::size_t delimiter = text.find('#');
  if (delimiter == std::string_view::npos) {
    return ParseError("expected '#' after the CAN identifier, found " + internal::Quote(text));
  }
  const std::string_view id_text = text.substr(0, delimiter);
  if (delimiter == 5) {
    return Error{ErrorCode::kUnsupported,
                 "CAN XL frames (5-digit priority/VCID before '#') are not supported, found " +
                     internal::Quote(text)};
  }
  if (delimiter != 3 && delimiter != 8) {
    return ParseError(
        "expected a 3-digit (standard) or 8-digit (extended) hex identifier before '#', found " +
        internal::Quote(id_text));
  }
  std::uint32_t id = 0;
  for (const char c : id_text) {
    const int nibble = HexValue(c);
    if (nibble < 0) {
      return ParseError("expected hex digits in the CAN identifier, found " +
                        internal::Quote(id_text));
    }
    id = (id << 4) | static_cast<std::uint32_t>(nibble);
  }
  if (delimiter == 3) {
    if (id > kCanSffMask) {
      return ParseError("expected a standard identifier 000..7FF, found " +
                        internal::Quote(id_text) + " (larger ones need the 8-digit form)");
    }
  } else if ((id & kCanFlagBits) != 0) {
    return ParseError(
        "expected an 8-digit identifier of at most 29 bits (0x1FFFFFFF), or an error frame with "
        "CAN_ERR_FLAG 0x20000000, found " +
        internal::Quote(id_text));
  } else if ((id & kCanErrFlag) != 0) {
    frame.error_frame = true;  // lib.c: 8 digits with CAN_ERR_FLAG are not an extended frame
    id &= kCanEffMask;
  } else {
    frame.extended = true;
  }
  frame.id = id;

  std::string_view rest = text.substr(delimiter + 1);
  if (!rest.empty() && (rest[0] == 'R' || rest[0] == 'r')) {
    if (frame.error_frame) {
      return ParseError("expected 8 data bytes in an error frame, found a remote request " +
                        internal::Quote(text));
    }
    frame.rtr = true;
    std::string_view length = rest.substr(1);
    if (length.empty()) return frame;
    if (length[0] < '0' || length[0] > '8') {
      return ParseError("expected nothing or a length 0..8 after 'R', found " +
                        internal::Quote(length));
    }
    frame.len = static_cast<std::uint8_t>(length[0] - '0');
    length.remove_prefix(1);
    if (length.empty()) return frame;
    if (frame.len != kCanMaxLen) {
      return ParseError("expected nothing after the remote request length, found " +
                        internal::Quote(length));
    }
    Result<std::uint8_t> raw_dlc = ParseRawDlc(length);
    if (!raw_dlc.ok()) return raw_dlc.error();
    frame.len8_dlc = *raw_dlc;
    return frame;
  }

  if (!rest.empty() && rest[0] == '#') {
    if (frame.error_frame) {
      return ParseError("expected a classic error frame, found CAN FD '##' in " +
                        internal::Quote(text));
    }
    const int flags = rest.size() >= 2 ? HexValue(rest[1]) : -1;
    if (flags < 0) {
      return ParseError("expected a CAN FD flags nibble after '##', found " +
                        (rest.size() >= 2 ? internal::Quote(rest.substr(1, 1))
                                          : std::string("the end of the frame")));
    }
    if (flags > (kCanFdBrs | kCanFdEsi | kCanFdFdf)) {
      return ParseError("expected CAN FD flags 0..7 (BRS=1, ESI=2, FDF=4), found " +
                        internal::Quote(rest.substr(1, 1)));
    }
    frame.fd = true;
    frame.fd_flags = static_cast<std::uint8_t>(flags);
    rest.remove_prefix(2);
  }

  // Data bytes as lib.c reads them: pairs of hex digits, each optionally preceded by one '.'.
  // Bytes past the maximum are counted (not stored) so that the message can say how many.
  std::size_t count = 0;
  std::size_t i = 0;
  while (i < rest.size()) {
    if (rest[i] == '.') {
      ++i;
      if (i == rest.size()) break;
    }
    if (rest[i] == '_') break;
    const int high = HexValue(rest[i]);
    if (high < 0) {
      return ParseError("expected hex data bytes, found " + internal::Quote(rest.substr(i, 1)) +
                        " in " + internal::Quote(text));
    }
    if (i + 1 == rest.size() || rest[i + 1] == '_' || rest[i + 1] == '.') {
      return ParseError(
          "expected an even number of hex digits (whole data bytes), found an odd number in " +
          internal::Quote(text));
    }
    const int low = HexValue(rest[i + 1]);
    if (low < 0) {
      return ParseError("expected hex data bytes, found " + internal::Quote(rest.substr(i + 1, 1)) +
                        " in " + internal::Quote(text));
    }
    if (count < frame.data.size()) frame.data[count] = static_cast<std::uint8_t>((high << 4) | low);
    ++count;
    i += 2;
  }
  const std::string count_text = std::to_string(count);
  if (!frame.fd && count > kCanMaxLen) {
    return ParseError("expected at most 8 data bytes in a classic CAN frame, found " + count_text);
  }
  if (frame.fd && count > kCanFdMaxLen) {
    return ParseError("expected at most 64 data bytes in a CAN FD frame, found " + count_text);
  }
  if (frame.fd && !IsValidCanFdLength(static_cast<unsigned>(count))) {
    return ParseError(
        "expected a CAN FD length of 0..8, 12, 16, 20, 24, 32, 48 or 64 bytes, found " +
        count_text);
  }
  if (frame.error_frame && count != kCanErrorFrameLen) {
    return ParseError("expected 8 data bytes in an error frame, found " + count_text);
  }
  frame.len = static_cast<std::uint8_t>(count);
  if (i < rest.size()) {
    if (frame.fd || frame.error_frame || count != kCanMaxLen) {
      return ParseError(
          "expected '_' and a raw DLC only after 8 data bytes of a classic frame, "
          "found " +
          internal::Quote(rest.substr(i)) + " after " + count_text + " bytes");
    }
    Result<std::uint8_t> raw_dlc = ParseRawDlc(rest.substr(i));
    if (!raw_dlc.ok()) return raw_dlc.error();
    frame.len8_dlc = *raw_dlc;
  }
  return frame;
}

Result<std::string> FormatCanFrameText(const CanFrame& frame) {
  if (Status valid = ValidateCanFrame(frame); !valid.ok()) return valid.error();
  std::string out;
  if (frame.error_frame) {
    AppendHex(out, frame.id | kCanErrFlag, 8);
  } else if (frame.extended) {
    AppendHex(out, frame.id, 8);
  } else {
    AppendHex(out, frame.id, 3);
  }
  out += '#';
  const bool raw_dlc = !frame.fd && frame.len == kCanMaxLen && frame.len8_dlc != 0;
  if (frame.rtr) {
    out += 'R';
    if (frame.len != 0) out += static_cast<char>('0' + frame.len);
  } else {
    if (frame.fd) {
      out += '#';
      out += kUpperHex[frame.fd_flags];
    }
    for (std::size_t i = 0; i < frame.len; ++i) AppendHex(out, frame.data[i], 2);
  }
  if (raw_dlc) {
    out += '_';
    out += kUpperHex[frame.len8_dlc];
  }
  return out;
}

Result<CandumpRecord> ParseCandumpLine(std::string_view line) {
  if (line.empty() || line[0] != '(') {
    return ParseError("expected '(' opening the timestamp, found " +
                      (line.empty() ? std::string("an empty line") : internal::Quote(line)));
  }
  const std::size_t close = line.find(')');
  if (close == std::string_view::npos) {
    return ParseError("expected ')' closing the timestamp, found none in " + internal::Quote(line));
  }
  const std::string_view stamp_text = line.substr(1, close - 1);
  const std::size_t dot = stamp_text.find('.');
  bool well_formed = dot != std::string_view::npos && dot > 0 &&
                     stamp_text.size() - dot - 1 == kCandumpFractionDigits;
  for (std::size_t i = 0; well_formed && i < stamp_text.size(); ++i) {
    well_formed = i == dot || IsDigit(stamp_text[i]);
  }
  if (!well_formed) {
    return ParseError(
        "expected a timestamp of seconds and 6 fractional digits like (1436509052.249713), "
        "found " +
        internal::Quote(line.substr(0, close + 1)));
  }
  Result<Timestamp> stamp = ParseDecimalSeconds(stamp_text);
  if (!stamp.ok()) return ParseError("timestamp: " + stamp.error().message);

  const std::string_view rest = line.substr(close + 1);
  if (rest.empty() || !IsBlank(rest[0])) {
    return ParseError(
        "expected a blank after the timestamp, found " +
        (rest.empty() ? std::string("the end of the line") : internal::Quote(rest.substr(0, 1))));
  }
  std::vector<std::string_view> fields;
  internal::SplitOnBlanks(rest, &fields);
  if (fields.size() < 2 || fields.size() > 3) {
    return ParseError(
        "expected an interface, a frame and optionally a direction (R or T) after the "
        "timestamp, found " +
        std::to_string(fields.size()) + " field(s)");
  }
  if (fields[0].size() > kMaxInterfaceNameLength) {
    return ParseError("expected an interface name of at most 15 characters, found " +
                      internal::Quote(fields[0]));
  }
  if (!IsPrintableName(fields[0])) {
    return ParseError("expected an interface name of printable ASCII characters, found " +
                      internal::Quote(fields[0]));
  }
  Result<CanFrame> frame = ParseCanFrameText(fields[1]);
  if (!frame.ok()) return frame.error();
  if (fields.size() == 3 && fields[2] != "R" && fields[2] != "T") {
    return ParseError("expected nothing or the direction 'R' or 'T' after the frame, found " +
                      internal::Quote(fields[2]));
  }
  return CandumpRecord{*stamp, std::string(fields[0]), *frame};
}

Result<std::string> FormatCandumpLine(const CandumpRecord& record) {
  const auto fail = [](std::string message) {
    return Error{ErrorCode::kInvalidArgument, std::move(message)};
  };
  if (record.stamp.ns() < 0) {
    return fail("candump timestamps cannot be negative, found " +
                FormatDecimalSeconds(record.stamp));
  }
  if (record.interface.empty() || record.interface.size() > kMaxInterfaceNameLength) {
    return fail("interface name must have 1..15 characters, found " +
                internal::Quote(record.interface));
  }
  if (!IsPrintableName(record.interface)) {
    return fail("interface name must be printable ASCII without blanks, found " +
                internal::Quote(record.interface));
  }
  Result<std::string> frame = FormatCanFrameText(record.frame);
  if (!frame.ok()) return frame.error();

  // Truncation to microseconds, as the kernel's ns -> struct timeval conversion does.
  const auto ns = static_cast<std::uint64_t>(record.stamp.ns());
  char stamp[48];
  std::snprintf(stamp, sizeof(stamp), "(%010llu.%06llu) ",
                static_cast<unsigned long long>(ns / 1'000'000'000ULL),
                static_cast<unsigned long long>((ns % 1'000'000'000ULL) / 1'000ULL));
  std::string out(stamp);
  out += record.interface;
  out += ' ';
  out += *frame;
  return out;
}

struct CandumpReader::State {
  State(std::istream& in, std::string name) : reader(in), source_name(std::move(name)) {}

  std::unique_ptr<std::ifstream> file;  // set when the reader opened the file itself
  internal::LineReader reader;
  std::string source_name;
  std::size_t comment_lines = 0;
};

CandumpReader::CandumpReader(std::unique_ptr<State> state) : state_(std::move(state)) {}

CandumpReader::CandumpReader(std::istream& in, std::string_view source_name)
    : state_(std::make_unique<State>(in, std::string(source_name))) {}

CandumpReader::CandumpReader(CandumpReader&&) noexcept = default;
CandumpReader& CandumpReader::operator=(CandumpReader&&) noexcept = default;
CandumpReader::~CandumpReader() = default;

Result<CandumpReader> CandumpReader::Open(const std::filesystem::path& path) {
  Result<std::ifstream> opened = internal::OpenForReading(path);
  if (!opened.ok()) return opened.error();
  auto file = std::make_unique<std::ifstream>(std::move(*opened));
  auto state = std::make_unique<State>(*file, path.string());
  state->file = std::move(file);
  return CandumpReader(std::move(state));
}

std::size_t CandumpReader::comment_lines() const {
  return state_->comment_lines;
}

Result<std::optional<CandumpRecord>> CandumpReader::Next() {
  std::string_view line;
  while (state_->reader.Next(&line)) {
    // canplayer treats every line that does not begin with '(' as a comment. A line that begins
    // with blanks and then '(' is a record that lost its first column, not a comment.
    const std::size_t first = line.find_first_not_of(" \t");
    if (first == std::string_view::npos || line[first] != '(') {
      ++state_->comment_lines;
      continue;
    }
    Result<CandumpRecord> record = ParseCandumpLine(line);
    if (record.ok()) return std::optional<CandumpRecord>(std::move(record).value());
    Error error = internal::ParseErrorAt(state_->source_name, state_->reader.line_number(),
                                         record.error().message);
    error.code = record.error().code;
    return error;
  }
  if (state_->reader.failed()) {
    return internal::ReadErrorAfter(state_->source_name, state_->reader.line_number());
  }
  return std::optional<CandumpRecord>();
}

Result<CandumpLog> ReadCandumpLog(std::istream& in, std::string_view source_name,
                                  CandumpReadMode mode) {
  CandumpLog log;
  CandumpReader reader(in, source_name);
  while (true) {
    Result<std::optional<CandumpRecord>> record = reader.Next();
    if (!record.ok()) {
      // A failed stream is the error of the whole read in either mode.
      if (mode == CandumpReadMode::kStrict || in.bad()) return record.error();
      log.line_errors.push_back(record.error());
      continue;
    }
    if (!*record) break;
    log.records.push_back(std::move(**record));
  }
  log.comment_lines = reader.comment_lines();
  return log;
}

Result<CandumpLog> ReadCandumpLog(const std::filesystem::path& path, CandumpReadMode mode) {
  Result<std::ifstream> file = internal::OpenForReading(path);
  if (!file.ok()) return file.error();
  return ReadCandumpLog(*file, path.string(), mode);
}

Result<std::string> FormatCandumpLog(std::span<const CandumpRecord> records) {
  std::string out;
  out.reserve(records.size() * 48);
  for (std::size_t i = 0; i < records.size(); ++i) {
    Result<std::string> line = FormatCandumpLine(records[i]);
    if (!line.ok()) {
      return Error{line.error().code, "record " + std::to_string(i) + ": " + line.error().message};
    }
    out += *line;
    out += '\n';
  }
  return out;
}

Status WriteCandumpLog(const std::filesystem::path& path, std::span<const CandumpRecord> records) {
  Result<std::string> text = FormatCandumpLog(records);
  if (!text.ok()) {
    return Error{text.error().code, path.string() + ": " + text.error().message};
  }
  return WriteFileAtomically(path, *text);
}

}  // namespace radcal::io
