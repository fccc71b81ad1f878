// Raw byte captures: what a serial port or a socket delivered, stored unchanged in a file.
//
// Radar drivers are tested by replaying captured bytes into their streaming decoders (the TI
// mmWave UART stream, CAN-FD payload streams). A capture has no structure of its own: it is read
// back whole for small golden tests, or in fixed-size chunks to feed a decoder the way a port
// would (ChunkedByteReader, chunked_byte_reader.hpp), and written atomically like every radcal
// file.
#pragma once

#include <cstdint>
#include <filesystem>
#include <istream>
#include <span>
#include <string_view>
#include <vector>

#include "radcal/core/result.hpp"

namespace radcal::io {

/// Reads a whole file as bytes. Errors: kNotFound, kIoError (message names the path).
Result<std::vector<std::uint8_t>> ReadByteCapture(const std::filesystem::path& path);

/// Reads a stream to its end as bytes; `source_name` names it in error messages.
Result<std::vector<std::uint8_t>> ReadByteCapture(std::istream& in, std::string_view source_name);

/// Writes bytes atomically (WriteFileAtomically).
Status WriteByteCapture(const std::filesystem::path& path, std::span<const std::uint8_t> bytes);

}  // namespace radcal::io
