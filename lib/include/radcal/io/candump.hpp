// candump logs: the text format of can-utils (`candump -l`, read back by canplayer).
//
// One frame per line, as can-utils candump.c writes it with lib.c's sprint_canframe():
//
//   (1436509052.249713) can0 123#DEADBEEF          classic, 11-bit id, 4 data bytes
//   (1436509052.249713) can0 12345678#00           classic, 29-bit id (8 hex digits)
//   (1436509052.249713) can0 123#R                 remote request, len 0
//   (1436509052.249713) can0 123#R5                remote request, len 5
//   (1436509052.249713) can0 123#1122334455667788_C   8 bytes sent with raw DLC 12 (len8_dlc)
//   (1436509052.249713) can0 123##5A1A2A3          CAN FD, flags nibble 5 (BRS|FDF), 3 bytes
//   (1436509052.249713) can0 20000080#0000000000000000   error frame (CAN_ERR_FLAG set)
//   (1436509052.249713) can0 123#DEADBEEF R        newer candump -x: direction R(x) or T(x)
//
// Timestamp: seconds '.' exactly 6 digits of microseconds in parentheses (candump writes the
// seconds zero-padded to 10 digits; canplayer rejects other fraction lengths, and so do we). The
// interface name (1..15 characters, IFNAMSIZ) follows after white space; candump right-aligns it
// to the longest name when logging several interfaces, so any run of blanks separates fields.
//
// The frame text follows lib.c parse_canframe(), which is stricter in some places and looser in
// others than candump's output; where lib.c silently accepts something malformed we reject it:
//   - accepted as lib.c does: lower-case hex digits; 'r' for 'R'; one optional '.' before each
//     data byte ("123#11.22.33", as cansend users type it). candump
//     never writes these, so such lines parse but are not canonical;
//   - rejected although lib.c tolerates them: characters after the payload, an odd number of hex
//     digits, more than 8 (classic) / 64 (FD) bytes, FD lengths that no DLC encodes (lib.c keeps
//     them and the kernel rounds up), a 3-digit identifier above 0x7FF, an 8-digit one with bits
//     30/31 set (lib.c would fold them into CAN_EFF_FLAG/CAN_RTR_FLAG), FD flags with bit 3 set,
//     an '_' raw DLC outside 9..F, RTR or FD error frames, error frames without 8 bytes;
//   - not supported: CAN XL frames (5-digit priority id, kUnsupported).
// The FD flags nibble is kept as written (lib.c ORs in CANFD_FDF) so that a line reads back and
// formats to the same text. Lines that do not begin with '(' are comments for canplayer (candump
// itself writes "DROPCOUNT: ..." notes into logs); ReadCandumpLog counts and skips them.
//
// Writing is the inverse for canonical lines: FormatCandumpLine(ParseCandumpLine(l)) == l when l
// has upper-case hex, no '.', no direction field and single spaces. The direction field is
// accepted but not kept (CandumpRecord has no place for it). Timestamps are written truncated
// to whole microseconds, as the kernel does when it hands candump a struct timeval.
#pragma once

#include <cstddef>
#include <filesystem>
#include <istream>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "radcal/core/result.hpp"
#include "radcal/core/time.hpp"
#include "radcal/io/can_frame.hpp"

namespace radcal::io {

struct CandumpRecord {
  Timestamp stamp;
  std::string interface;
  CanFrame frame;

  friend bool operator==(const CandumpRecord&, const CandumpRecord&) = default;
};

/// Parses the frame part of a line ("123#DEADBEEF"), as lib.c parse_canframe() with the
/// strictness described above. kParseError (kUnsupported for CAN XL); no location in the message.
Result<CanFrame> ParseCanFrameText(std::string_view text);

/// Formats a frame like lib.c sprint_canframe() without separators. kInvalidArgument if
/// ValidateCanFrame fails.
Result<std::string> FormatCanFrameText(const CanFrame& frame);

/// Parses one log line (without its line terminator). The message says what was expected and
/// what was found, without file or line, so that a replay can count a bad line and go on.
Result<CandumpRecord> ParseCandumpLine(std::string_view line);

/// Formats one record as candump -l does, without newline. kInvalidArgument for an invalid frame,
/// a negative timestamp, or an interface name that is empty, longer than 15 characters or
/// contains white space.
Result<std::string> FormatCandumpLine(const CandumpRecord& record);

enum class CandumpReadMode {
  kCollectErrors,  // keep going: bad lines are reported in CandumpLog::line_errors
  kStrict,         // the first bad line is the error of the whole read
};

struct CandumpLog {
  std::vector<CandumpRecord> records;
  /// One entry per bad line, message "source:line: ...", in file order (kCollectErrors only).
  std::vector<Error> line_errors;
  /// Blank lines and lines not beginning with '(' (comments for canplayer), skipped.
  std::size_t comment_lines = 0;
};

/// Reads a candump log line by line, so that a recording of hours never sits in memory. Comment
/// lines are skipped and counted; a bad line is returned by Next() as an error naming its line, and
/// the next call goes on after it. A read error ends reading.
class CandumpReader {
 public:
  /// Errors: kNotFound / kIoError.
  static Result<CandumpReader> Open(const std::filesystem::path& path);
  /// Reads from a stream the caller keeps alive.
  CandumpReader(std::istream& in, std::string_view source_name);

  CandumpReader(CandumpReader&&) noexcept;
  CandumpReader& operator=(CandumpReader&&) noexcept;
  ~CandumpReader();

  /// The next record, std::nullopt at the end of the input, or the problem of the next bad line.
  Result<std::optional<CandumpRecord>> Next();
  std::size_t comment_lines() const;

 private:
  struct State;
  explicit CandumpReader(std::unique_ptr<State> state);
  std::unique_ptr<State> state_;
};

/// Reads a candump log file. The Result fails for an unreadable file, and in kStrict mode also
/// for the first bad line.
Result<CandumpLog> ReadCandumpLog(const std::filesystem::path& path,
                                  CandumpReadMode mode = CandumpReadMode::kCollectErrors);

/// Reads candump text from a stream; `source_name` names it in error messages.
Result<CandumpLog> ReadCandumpLog(std::istream& in, std::string_view source_name,
                                  CandumpReadMode mode = CandumpReadMode::kCollectErrors);

/// Formats records as a candump log ('\n' after every line). Fails with kInvalidArgument naming
/// the record index if any record cannot be formatted.
Result<std::string> FormatCandumpLog(std::span<const CandumpRecord> records);

/// FormatCandumpLog, then WriteFileAtomically.
Status WriteCandumpLog(const std::filesystem::path& path, std::span<const CandumpRecord> records);

}  // namespace radcal::io
