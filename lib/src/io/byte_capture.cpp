#include "radcal/io/byte_capture.hpp"

#include <iterator>

#include "radcal/io/atomic_file.hpp"
#include "text_input.hpp"

namespace radcal::io {

Result<std::vector<std::uint8_t>> ReadByteCapture(std::istream& in, std::string_view source_name) {
  std::vector<std::uint8_t> bytes;
  constexpr std::size_t kBlock = 1 << 16;
  while (true) {
    const std::size_t old_size = bytes.size();
    bytes.resize(old_size + kBlock);
    // istream::read works on char; uint8_t and char share their object representation.
    in.read(reinterpret_cast<char*>(bytes.data() + old_size), static_cast<std::streamsize>(kBlock));
    bytes.resize(old_size + static_cast<std::size_t>(in.gcount()));
    if (in.bad()) {
      return Error{ErrorCode::kIoError, std::string(source_name) + ": read error after byte " +
                                            std::to_string(bytes.size())};
    }
    if (in.eof()) break;
  }
  return bytes;
}

Result<std::vector<std::uint8_t>> ReadByteCapture(const std::filesystem::path& path) {
  Result<std::ifstream> file = internal::OpenForReading(path);
  if (!file.ok()) return file.error();
  return ReadByteCapture(*file, path.string());
}

Status WriteByteCapture(const std::filesystem::path& path, std::span<const std::uint8_t> bytes) {
  return WriteFileAtomically(path, bytes);
}

}  // namespace radcal::io
