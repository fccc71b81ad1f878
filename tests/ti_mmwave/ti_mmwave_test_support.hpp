// Shared pieces of the TI mmWave tests: the real captures and a decoder run that collects
// everything it emits.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "../support/test_data.hpp"
#include "radcal/io/byte_capture.hpp"
#include "radcal/ti_mmwave/uart_frame_decoder.hpp"

namespace radcal::ti_mmwave::testing {

/// A TI UART capture of the data folder (tests that read one start with
/// RADCAL_SKIP_WITHOUT_TEST_DATA()).
inline std::filesystem::path CapturePath(const std::string& name) {
  return ::radcal::testing::TestDataPath("ti-uart/" + name);
}

inline std::vector<std::uint8_t> ReadCapture(const std::string& name) {
  Result<std::vector<std::uint8_t>> bytes = io::ReadByteCapture(CapturePath(name));
  EXPECT_TRUE(bytes.ok()) << (bytes.ok() ? "" : bytes.error().ToString());
  return bytes.ok() ? std::move(bytes).value() : std::vector<std::uint8_t>{};
}

/// 10 us per byte: arrival times of any chunking are exact integers, so stamps can be compared
/// exactly across chunkings.
inline constexpr std::uint32_t kExactBaud = 1'000'000;
inline constexpr std::int64_t kExactByteNs = 10'000;

struct Decoded {
  std::vector<UartFrame> frames;
  std::vector<DroppedPacket> drops;
  UartDecoderStats stats;
};

/// Feeds `bytes` in chunks whose sizes `next_size` chooses; chunk arrivals follow the line rate
/// (stream offset x kExactByteNs). Calls Finish() at the end.
inline Decoded DecodeStream(std::span<const std::uint8_t> bytes, UartDecoderOptions options,
                            const std::function<std::size_t()>& next_size) {
  options.baud_rate = kExactBaud;
  options.bits_per_byte = 10;
  Decoded out;
  UartFrameDecoder decoder(
      options, [&out](UartFrame&& frame) { out.frames.push_back(std::move(frame)); },
      [&out](const DroppedPacket& dropped) { out.drops.push_back(dropped); });
  std::size_t offset = 0;
  while (offset < bytes.size()) {
    const std::size_t size = std::min(next_size(), bytes.size() - offset);
    decoder.Feed(bytes.subspan(offset, size),
                 Timestamp(static_cast<std::int64_t>(offset) * kExactByteNs));
    EXPECT_LE(decoder.buffered_bytes(), options.max_packet_len);
    offset += size;
  }
  decoder.Finish();
  out.stats = decoder.stats();
  return out;
}

inline Decoded DecodeWhole(std::span<const std::uint8_t> bytes, const UartDecoderOptions& options) {
  return DecodeStream(bytes, options, [&bytes] { return bytes.size(); });
}

/// Every byte fed is accounted for exactly once after Finish().
inline std::uint64_t AccountedBytes(const Decoded& decoded) {
  std::uint64_t emitted = 0;
  for (const UartFrame& frame : decoded.frames) emitted += frame.packet_len;
  return emitted + decoded.stats.garbage_bytes + decoded.stats.dropped_bytes;
}

}  // namespace radcal::ti_mmwave::testing
