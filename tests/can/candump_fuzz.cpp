// libFuzzer target: arbitrary bytes -> lines -> io::ParseCandumpLine. Whatever parses must format
// (io::FormatCandumpLine), and the formatted line must parse back to the same record and format
// to the same text: the candump reader and writer are inverse on everything they accept.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "radcal/io/candump.hpp"

namespace {

void Check(bool condition) {
  if (!condition) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace radcal;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  std::size_t start = 0;
  while (start <= text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view line = text.substr(start, end - start);
    start = end + 1;
    const Result<io::CandumpRecord> record = io::ParseCandumpLine(line);
    if (!record.ok()) continue;
    const Result<std::string> formatted = io::FormatCandumpLine(*record);
    Check(formatted.ok());
    const Result<io::CandumpRecord> reparsed = io::ParseCandumpLine(*formatted);
    Check(reparsed.ok());
    Check(*reparsed == *record);
    const Result<std::string> reformatted = io::FormatCandumpLine(*reparsed);
    Check(reformatted.ok() && *reformatted == *formatted);
  }
  return 0;
}
