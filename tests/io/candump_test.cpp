#include "radcal/io/candump.hpp"

#include <gtest/gtest.h>

#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "temp_folder.hpp"

namespace radcal::io {
namespace {

using testing::TempFolder;

std::string Repeat(const std::string& text, int times) {
  std::string out;
  for (int i = 0; i < times; ++i) out += text;
  return out;
}

CanFrame Classic(std::uint32_t id, std::vector<std::uint8_t> bytes) {
  CanFrame frame;
  frame.id = id;
  frame.len = static_cast<std::uint8_t>(bytes.size());
  for (std::size_t i = 0; i < bytes.size(); ++i) frame.data[i] = bytes[i];
  return frame;
}

struct CanonicalCase {
  std::string line;
  CanFrame frame;
};

std::vector<CanonicalCase> CanonicalCases() {
  std::vector<CanonicalCase> cases;
  cases.push_back(
      {"(1436509052.249713) can0 123#DEADBEEF", Classic(0x123, {0xDE, 0xAD, 0xBE, 0xEF})});
  cases.push_back({"(1436509052.249713) can0 123#", Classic(0x123, {})});
  cases.push_back(
      {"(0000000001.000001) vcan0 7FF#0102030405060708", Classic(0x7FF, {1, 2, 3, 4, 5, 6, 7, 8})});
  cases.push_back({"(1436509052.249713) can0 000#00", Classic(0x000, {0})});
  {
    CanFrame f = Classic(0x12345678, {0x00});
    f.extended = true;
    cases.push_back({"(1436509052.249713) can0 12345678#00", f});
    f = Classic(0x123, {});
    f.extended = true;
    cases.push_back({"(1436509052.249713) can0 00000123#", f});
    f = Classic(0x1FFFFFFF, {0x11});
    f.extended = true;
    cases.push_back({"(1436509052.249713) can0 1FFFFFFF#11", f});
  }
  {
    CanFrame f = Classic(0x123, {});
    f.rtr = true;
    cases.push_back({"(1436509052.249713) can0 123#R", f});
    f.len = 5;
    cases.push_back({"(1436509052.249713) can0 123#R5", f});
    f.len = 8;
    f.len8_dlc = 9;
    cases.push_back({"(1436509052.249713) can0 123#R8_9", f});
    f = Classic(0x1ABCDEF0, {});
    f.rtr = true;
    f.extended = true;
    f.len = 2;
    cases.push_back({"(1436509052.249713) can0 1ABCDEF0#R2", f});
  }
  {
    CanFrame f = Classic(0x123, {0x11, 0x22, 0x33, 0x44, 0x55, 0x66, 0x77, 0x88});
    f.len8_dlc = 0xC;
    cases.push_back({"(1436509052.249713) can0 123#1122334455667788_C", f});
  }
  {
    CanFrame f = Classic(0x123, {});
    f.fd = true;
    cases.push_back({"(1436509052.249713) can1 123##0", f});
    f = Classic(0x123, {0xDE, 0xAD, 0xBE, 0xEF});
    f.fd = true;
    f.fd_flags = kCanFdBrs;
    cases.push_back({"(1436509052.249713) can1 123##1DEADBEEF", f});
    f = Classic(0x123, std::vector<std::uint8_t>(12, 0xA5));
    f.fd = true;
    f.fd_flags = kCanFdFdf;
    cases.push_back({"(1436509052.249713) can1 123##4" + Repeat("A5", 12), f});
    std::vector<std::uint8_t> bytes(64);
    for (int i = 0; i < 64; ++i) bytes[i] = static_cast<std::uint8_t>(i * 4);
    f = Classic(0x12345678, bytes);
    f.fd = true;
    f.extended = true;
    f.fd_flags = kCanFdBrs | kCanFdFdf;
    std::string hex;
    for (int i = 0; i < 64; ++i) {
      const char digits[] = "0123456789ABCDEF";
      hex += digits[(i * 4) >> 4];
      hex += digits[(i * 4) & 0xF];
    }
    cases.push_back({"(1700000000.123456) can1 12345678##5" + hex, f});
    f = Classic(0x7FF, {1, 2, 3, 4, 5, 6, 7, 8});
    f.fd = true;
    f.fd_flags = kCanFdEsi | kCanFdBrs;
    cases.push_back({"(1436509052.249713) can1 7FF##30102030405060708", f});
  }
  {
    CanFrame f = Classic(0x80, {0, 0, 0, 0, 0, 0, 0, 0});  // CAN_ERR_BUSOFF
    f.error_frame = true;
    cases.push_back({"(1436509052.249713) can0 20000080#0000000000000000", f});
    f = Classic(0x4, {0, 0x04, 0, 0, 0, 0, 0x7F, 0x80});  // CAN_ERR_CRTL, rx warning, counters
    f.error_frame = true;
    cases.push_back({"(1436509052.249713) can0 20000004#0004000000007F80", f});
  }
  return cases;
}

TEST(Candump, CanonicalLinesParseToTheExpectedFrameAndFormatBackIdentically) {
  for (const CanonicalCase& c : CanonicalCases()) {
    SCOPED_TRACE(c.line);
    const Result<CandumpRecord> record = ParseCandumpLine(c.line);
    ASSERT_TRUE(record.ok()) << record.error().message;
    EXPECT_EQ(record->frame, c.frame);
    EXPECT_TRUE(ValidateCanFrame(record->frame).ok());
    const Result<std::string> formatted = FormatCandumpLine(*record);
    ASSERT_TRUE(formatted.ok()) << formatted.error().message;
    EXPECT_EQ(*formatted, c.line);
  }
}

TEST(Candump, TimestampAndInterfaceAreExact) {
  const Result<CandumpRecord> record = ParseCandumpLine("(1436509052.249713) can0 123#DEADBEEF");
  ASSERT_TRUE(record.ok());
  EXPECT_EQ(record->stamp.ns(), 1'436'509'052'249'713'000);
  EXPECT_EQ(record->interface, "can0");
}

TEST(Candump, AcceptsWhatLibCAcceptsAndFormatsItCanonically) {
  const struct {
    const char* line;
    const char* canonical;
  } cases[] = {
      {"(1436509052.249713) can0 123#deadbeef", "(1436509052.249713) can0 123#DEADBEEF"},
      {"(1436509052.249713) can0 1abcdef0#r", "(1436509052.249713) can0 1ABCDEF0#R"},
      {"(1436509052.249713) can0 123#DE.AD.BE.EF", "(1436509052.249713) can0 123#DEADBEEF"},
      {"(1436509052.249713) can0 123#.DE.AD.", "(1436509052.249713) can0 123#DEAD"},
      {"(1436509052.249713) can1 123##1.DE.AD", "(1436509052.249713) can1 123##1DEAD"},
      {"(1436509052.249713) can0 123#R0", "(1436509052.249713) can0 123#R"},
      {"(1436509052.249713) can0 123#11 R", "(1436509052.249713) can0 123#11"},
      {"(1436509052.249713) can0 123#11 T", "(1436509052.249713) can0 123#11"},
      {"(1436509052.249713)   can0 123#11", "(1436509052.249713) can0 123#11"},
      {"(1436509052.249713)\tcan0\t123#11  ", "(1436509052.249713) can0 123#11"},
      {"(1.000000) can0 123#", "(0000000001.000000) can0 123#"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.line);
    const Result<CandumpRecord> record = ParseCandumpLine(c.line);
    ASSERT_TRUE(record.ok()) << record.error().message;
    const Result<std::string> formatted = FormatCandumpLine(*record);
    ASSERT_TRUE(formatted.ok()) << formatted.error().message;
    EXPECT_EQ(*formatted, c.canonical);
  }
}

TEST(Candump, RejectsMalformedLinesWithWhatWasExpected) {
  const std::string t = "(1436509052.249713) can0 ";
  const struct {
    const char* name;
    std::string line;
    std::string message;
    ErrorCode code = ErrorCode::kParseError;
  } cases[] = {
      {"bad hex in data", t + "123#DEADBEEG",
       "expected hex data bytes, found 'G' in '123#DEADBEEG'"},
      {"bad hex in id", t + "12G#00", "expected hex digits in the CAN identifier, found '12G'"},
      {"odd number of digits", t + "123#ABC",
       "expected an even number of hex digits (whole data bytes), found an odd number in "
       "'123#ABC'"},
      {"odd digits before a dot", t + "123#A.BC",
       "expected an even number of hex digits (whole data bytes), found an odd number in "
       "'123#A.BC'"},
      {"two dots", t + "123#11..22", "expected hex data bytes, found '.' in '123#11..22'"},
      {"classic payload too long", t + "123#112233445566778899",
       "expected at most 8 data bytes in a classic CAN frame, found 9"},
      {"FD payload too long", t + "123##0" + Repeat("00", 65),
       "expected at most 64 data bytes in a CAN FD frame, found 65"},
      {"invalid FD length", t + "123##0" + Repeat("00", 9),
       "expected a CAN FD length of 0..8, 12, 16, 20, 24, 32, 48 or 64 bytes, found 9"},
      {"invalid FD length 63", t + "123##1" + Repeat("FF", 63),
       "expected a CAN FD length of 0..8, 12, 16, 20, 24, 32, 48 or 64 bytes, found 63"},
      {"flags nibble with bit 3", t + "123##8DEAD",
       "expected CAN FD flags 0..7 (BRS=1, ESI=2, FDF=4), found '8'"},
      {"flags nibble F", t + "123##FDEAD",
       "expected CAN FD flags 0..7 (BRS=1, ESI=2, FDF=4), found 'F'"},
      {"flags nibble not hex", t + "123##GDEAD",
       "expected a CAN FD flags nibble after '##', found 'G'"},
      {"flags nibble missing", t + "123##",
       "expected a CAN FD flags nibble after '##', found the end of the frame"},
      {"no opening parenthesis", "1436509052.249713) can0 123#00",
       "expected '(' opening the timestamp, found '1436509052.249713) can0 123#00'"},
      {"no parentheses", "1436509052.249713 can0 123#00",
       "expected '(' opening the timestamp, found '1436509052.249713 can0 123#00'"},
      {"no closing parenthesis", "(1436509052.249713 can0 123#00",
       "expected ')' closing the timestamp, found none in '(1436509052.249713 can0 123#00'"},
      {"empty line", "", "expected '(' opening the timestamp, found an empty line"},
      {"milliseconds", "(1436509052.249) can0 123#00",
       "expected a timestamp of seconds and 6 fractional digits like (1436509052.249713), found "
       "'(1436509052.249)'"},
      {"nanoseconds", "(1436509052.249713000) can0 123#00",
       "expected a timestamp of seconds and 6 fractional digits like (1436509052.249713), found "
       "'(1436509052.249713000)'"},
      {"signed timestamp", "(-1.000000) can0 123#00",
       "expected a timestamp of seconds and 6 fractional digits like (1436509052.249713), found "
       "'(-1.000000)'"},
      {"timestamp beyond int64 ns", "(99999999999.000000) can0 123#00",
       "timestamp: expected seconds within the int64 nanosecond range (about +-9.22e9 s), found "
       "'99999999999.000000'"},
      {"standard id above 7FF", t + "800#00",
       "expected a standard identifier 000..7FF, found '800' (larger ones need the 8-digit form)"},
      {"extended id above 29 bits", t + "40000000#00",
       "expected an 8-digit identifier of at most 29 bits (0x1FFFFFFF), or an error frame with "
       "CAN_ERR_FLAG 0x20000000, found '40000000'"},
      {"EFF flag spelled out", t + "80000123#00",
       "expected an 8-digit identifier of at most 29 bits (0x1FFFFFFF), or an error frame with "
       "CAN_ERR_FLAG 0x20000000, found '80000123'"},
      {"four digit id", t + "1234#00",
       "expected a 3-digit (standard) or 8-digit (extended) hex identifier before '#', found "
       "'1234'"},
      {"no delimiter", t + "123DEAD", "expected '#' after the CAN identifier, found '123DEAD'"},
      {"CAN XL", t + "12345#80:00:11223344#AA",
       "CAN XL frames (5-digit priority/VCID before '#') are not supported, found "
       "'12345#80:00:11223344#AA'",
       ErrorCode::kUnsupported},
      {"short error frame", t + "20000080#00", "expected 8 data bytes in an error frame, found 1"},
      {"RTR error frame", t + "20000080#R",
       "expected 8 data bytes in an error frame, found a remote request '20000080#R'"},
      {"FD error frame", t + "20000080##0",
       "expected a classic error frame, found CAN FD '##' in '20000080##0'"},
      {"raw DLC 8", t + "123#1122334455667788_8",
       "expected a raw DLC '_9'..'_F' after 8 bytes, found '_8'"},
      {"raw DLC two digits", t + "123#1122334455667788_9A",
       "expected a raw DLC '_9'..'_F' after 8 bytes, found '_9A'"},
      {"raw DLC after short payload", t + "123#11_9",
       "expected '_' and a raw DLC only after 8 data bytes of a classic frame, found '_9' after 1 "
       "bytes"},
      {"raw DLC on FD", t + "123##01122334455667788_9",
       "expected '_' and a raw DLC only after 8 data bytes of a classic frame, found '_9' after 8 "
       "bytes"},
      {"RTR length 9", t + "123#R9", "expected nothing or a length 0..8 after 'R', found '9'"},
      {"RTR with data", t + "123#R5AA",
       "expected nothing after the remote request length, found 'AA'"},
      {"unknown direction", t + "123#00 X",
       "expected nothing or the direction 'R' or 'T' after the frame, found 'X'"},
      {"too many fields", t + "123#00 R extra",
       "expected an interface, a frame and optionally a direction (R or T) after the timestamp, "
       "found 4 field(s)"},
      {"missing frame", "(1436509052.249713) can0",
       "expected an interface, a frame and optionally a direction (R or T) after the timestamp, "
       "found 1 field(s)"},
      {"no blank after timestamp", "(1436509052.249713)can0 123#00",
       "expected a blank after the timestamp, found 'c'"},
      {"interface too long", "(1436509052.249713) averyveryverylongname 123#00",
       "expected an interface name of at most 15 characters, found 'averyveryverylongname'"},
  };
  for (const auto& c : cases) {
    const Result<CandumpRecord> record = ParseCandumpLine(c.line);
    ASSERT_FALSE(record.ok()) << c.name << ": accepted " << c.line;
    EXPECT_EQ(record.error().code, c.code) << c.name;
    EXPECT_EQ(record.error().message, c.message) << c.name;
  }
}

// Found by fuzzing: control bytes other than space and tab do not split fields, so they reached
// the interface name, which the writer then refused to write back.
TEST(Candump, InterfaceNamesWithControlBytesAreRejected) {
  for (const std::string name : {"ca\rn0", "ca\vn0", "ca\fn0", "ca\x01n0", "ca\x7Fn0"}) {
    const Result<CandumpRecord> record =
        ParseCandumpLine("(1436509052.249713) " + name + " 123#11");
    ASSERT_FALSE(record.ok()) << "interface bytes: " << name.size();
    EXPECT_EQ(record.error().code, ErrorCode::kParseError);
    EXPECT_NE(record.error().message.find("expected an interface name of printable ASCII"),
              std::string::npos)
        << record.error().message;
  }
}

TEST(Candump, ReaderCollectsPerLineErrorsAndGoesOn) {
  const std::string log =
      "(1436509052.249713) can0 123#DEADBEEF\n"
      "(1436509052.249800) can0 123#ABC\n"
      "DROPCOUNT: dropped 3 CAN frames on 'can0' socket (total drops 3)\n"
      "\n"
      "(1436509052.250000) can0 800#00\n"
      "  (1436509052.250100) can0 123#00\n"
      "(1436509052.250200) can1 123##1AA\r\n"
      "(1436509052.250300) can0 456#R";  // complete last line without newline
  std::istringstream in(log);
  const Result<CandumpLog> read = ReadCandumpLog(in, "can.log");
  ASSERT_TRUE(read.ok()) << read.error().message;
  ASSERT_EQ(read->records.size(), 3u);
  EXPECT_EQ(read->records[0].frame.id, 0x123u);
  EXPECT_EQ(read->records[1].interface, "can1");
  EXPECT_TRUE(read->records[1].frame.fd);
  EXPECT_TRUE(read->records[2].frame.rtr);
  EXPECT_EQ(read->comment_lines, 2u);
  ASSERT_EQ(read->line_errors.size(), 3u);
  EXPECT_EQ(read->line_errors[0].message,
            "can.log:2: expected an even number of hex digits (whole data bytes), found an odd "
            "number in '123#ABC'");
  EXPECT_EQ(read->line_errors[1].message,
            "can.log:5: expected a standard identifier 000..7FF, found '800' (larger ones need the "
            "8-digit form)");
  EXPECT_EQ(read->line_errors[2].message,
            "can.log:6: expected '(' opening the timestamp, found '  (1436509052.250100) can0 "
            "123#00'");
  for (const Error& error : read->line_errors) EXPECT_EQ(error.code, ErrorCode::kParseError);
}

TEST(Candump, StrictReaderStopsAtTheFirstBadLine) {
  std::istringstream in(
      "(1436509052.249713) can0 123#DEADBEEF\n"
      "(1436509052.249800) can0 123##9AA\n"
      "(1436509052.249900) can0 123#ABC\n");
  const Result<CandumpLog> read = ReadCandumpLog(in, "can.log", CandumpReadMode::kStrict);
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.error().code, ErrorCode::kParseError);
  EXPECT_EQ(read.error().message,
            "can.log:2: expected CAN FD flags 0..7 (BRS=1, ESI=2, FDF=4), found '9'");
}

TEST(Candump, WriteThenReadGivesTheSameRecords) {
  std::vector<CandumpRecord> records;
  for (const CanonicalCase& c : CanonicalCases()) {
    Result<CandumpRecord> record = ParseCandumpLine(c.line);
    ASSERT_TRUE(record.ok());
    records.push_back(*record);
  }
  TempFolder folder;
  const auto path = folder.path() / "can.log";
  ASSERT_TRUE(WriteCandumpLog(path, records).ok());
  const Result<CandumpLog> read = ReadCandumpLog(path, CandumpReadMode::kStrict);
  ASSERT_TRUE(read.ok()) << read.error().message;
  EXPECT_EQ(read->records, records);
  EXPECT_EQ(read->comment_lines, 0u);
  EXPECT_EQ(folder.Entries(), (std::set<std::string>{"can.log"}));
  // The file is exactly the canonical lines.
  std::string expected;
  for (const CanonicalCase& c : CanonicalCases()) expected += c.line + "\n";
  EXPECT_EQ(testing::ReadWholeFile(path), expected);
}

TEST(Candump, WriterTruncatesToMicrosecondsAndRefusesUnloggableRecords) {
  CandumpRecord record{Timestamp(1'000'001'999), "can0", Classic(0x321, {0x01})};
  Result<std::string> line = FormatCandumpLine(record);
  ASSERT_TRUE(line.ok());
  EXPECT_EQ(*line, "(0000000001.000001) can0 321#01");

  record.stamp = Timestamp(-1);
  line = FormatCandumpLine(record);
  ASSERT_FALSE(line.ok());
  EXPECT_EQ(line.error().code, ErrorCode::kInvalidArgument);
  EXPECT_EQ(line.error().message, "candump timestamps cannot be negative, found -0.000000001");

  record.stamp = Timestamp(0);
  record.interface = "can 0";
  line = FormatCandumpLine(record);
  ASSERT_FALSE(line.ok());
  EXPECT_EQ(line.error().message,
            "interface name must be printable ASCII without blanks, found 'can 0'");
  record.interface = "";
  EXPECT_FALSE(FormatCandumpLine(record).ok());
  record.interface = "sixteen_chars_ab";
  EXPECT_FALSE(FormatCandumpLine(record).ok());

  record.interface = "can0";
  record.frame.id = 0x800;  // standard frame with a 12-bit id
  line = FormatCandumpLine(record);
  ASSERT_FALSE(line.ok());
  EXPECT_EQ(line.error().message, "standard identifier exceeds 11 bits (0x7FF)");
  const std::vector<CandumpRecord> records = {record};
  const Result<std::string> log = FormatCandumpLog(records);
  ASSERT_FALSE(log.ok());
  EXPECT_EQ(log.error().message, "record 0: standard identifier exceeds 11 bits (0x7FF)");
}

TEST(CanFrame, ValidationRejectsFramesThatCannotExist) {
  const auto message = [](const CanFrame& frame) {
    const Status status = ValidateCanFrame(frame);
    return status.ok() ? std::string("ok") : status.error().message;
  };
  CanFrame f = Classic(0x123, {});
  EXPECT_EQ(message(f), "ok");
  f.len = 9;
  EXPECT_EQ(message(f), "classic CAN length 9 exceeds 8");
  f.fd = true;
  EXPECT_EQ(message(f), "CAN FD length 9 is not 0..8, 12, 16, 20, 24, 32, 48 or 64");
  f.len = 12;
  EXPECT_EQ(message(f), "ok");
  f.fd_flags = 8;
  EXPECT_EQ(message(f), "CAN FD flags use only bits 0..2 (BRS=1, ESI=2, FDF=4)");
  f.fd_flags = 0;
  f.rtr = true;
  EXPECT_EQ(message(f), "CAN FD has no remote frames");
  f = Classic(0x123, {1});
  f.fd_flags = 1;
  EXPECT_EQ(message(f), "flags apply to CAN FD frames only");
  f = Classic(0x123, {1});
  f.len8_dlc = 9;
  EXPECT_EQ(message(f), "len8_dlc must be 9..15 and requires len 8");
  f = Classic(0x20000000, {});
  f.extended = true;
  EXPECT_EQ(message(f), "extended identifier exceeds 29 bits (0x1FFFFFFF)");
  f = Classic(0x80, {1, 2});
  f.error_frame = true;
  EXPECT_EQ(message(f), "an error frame carries 8 data bytes, not 2");
  EXPECT_TRUE(IsValidCanFdLength(48));
  EXPECT_FALSE(IsValidCanFdLength(49));
  EXPECT_FALSE(IsValidCanFdLength(65));
}

// Random edits of valid lines must never crash the parser (run under ASan in CI), and whatever it
// accepts must be a valid frame whose canonical text parses back to the same record.
TEST(Candump, MutatedLinesAreRejectedOrCanonicalisedConsistently) {
  std::vector<std::string> seeds;
  for (const CanonicalCase& c : CanonicalCases()) seeds.push_back(c.line);
  const std::string alphabet = "0123456789ABCDEFabcdefGR#._() \tT-+xX";
  std::mt19937 random(99);
  std::size_t accepted = 0;
  for (int trial = 0; trial < 30000; ++trial) {
    std::string line = seeds[random() % seeds.size()];
    const int edits = 1 + static_cast<int>(random() % 3);
    for (int e = 0; e < edits && !line.empty(); ++e) {
      const std::size_t at = random() % line.size();
      const char c = alphabet[random() % alphabet.size()];
      switch (random() % 3) {
        case 0:
          line[at] = c;
          break;
        case 1:
          line.insert(line.begin() + static_cast<std::ptrdiff_t>(at), c);
          break;
        default:
          line.erase(at, 1);
      }
    }
    const Result<CandumpRecord> record = ParseCandumpLine(line);
    if (!record.ok()) {
      EXPECT_FALSE(record.error().message.empty());
      continue;
    }
    ++accepted;
    ASSERT_TRUE(ValidateCanFrame(record->frame).ok()) << line;
    const Result<std::string> canonical = FormatCandumpLine(*record);
    ASSERT_TRUE(canonical.ok()) << line << ": " << canonical.error().message;
    const Result<CandumpRecord> again = ParseCandumpLine(*canonical);
    ASSERT_TRUE(again.ok()) << *canonical;
    ASSERT_EQ(*again, *record) << line << " -> " << *canonical;
  }
  // The edits must leave a fair share of lines valid, or the property above is never exercised.
  EXPECT_GT(accepted, 1000u);
}

}  // namespace
}  // namespace radcal::io
