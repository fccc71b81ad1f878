// The byte format through which the ti_can_reassembler fuzz target reads a CAN frame sequence,
// and its inverse for writing seeds. Chosen so that most mutations stay inside the TI scheme:
//   byte 0: bit 0 classic mode; bits 1..3 the sensor offset (value << 8)
//   then per frame: [tag][length code][data bytes]
//     tag % 20: 0 header id, 1 padding id, 2..17 TLV type tag-2, 18 a foreign id, 19 the header
//               id of another sensor offset; tag bit 7 makes the frame an 11-bit one (foreign)
//     length code % 16 indexes the CAN FD lengths 0..8, 12, 16, 20, 24, 32, 48, 64 (at most 8
//               for classic mode); data bytes missing at the end of the input are zero
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "radcal/can/ti_can_options.hpp"
#include "radcal/io/can_frame.hpp"

namespace radcal::can::fuzz {

inline constexpr std::array<std::uint8_t, 16> kLengths = {0, 1,  2,  3,  4,  5,  6,  7,
                                                          8, 12, 16, 20, 24, 32, 48, 64};
inline constexpr std::uint32_t kForeignId = 0x18FF0001;
inline constexpr std::uint8_t kTagForeign = 18;
inline constexpr std::uint8_t kTagOtherSensor = 19;
inline constexpr std::uint8_t kTagStandard = 0x80;

struct FuzzInput {
  TiCanOptions options;
  std::vector<io::CanFrame> frames;
};

inline FuzzInput ParseFuzzInput(std::span<const std::uint8_t> bytes) {
  FuzzInput input;
  if (bytes.empty()) return input;
  input.options.mode = (bytes[0] & 1) != 0 ? TiCanMode::kClassic : TiCanMode::kFd;
  input.options.sensor_offset = static_cast<std::uint32_t>((bytes[0] >> 1) & 7) << 8;
  const std::uint32_t other_offset = input.options.sensor_offset ^ 0x100;
  std::size_t at = 1;
  while (at + 2 <= bytes.size()) {
    const std::uint8_t tag = bytes[at];
    std::uint8_t len = kLengths[bytes[at + 1] % kLengths.size()];
    at += 2;
    const bool fd = input.options.mode == TiCanMode::kFd;
    if (!fd) len = std::min<std::uint8_t>(len, io::kCanMaxLen);
    io::CanFrame frame;
    frame.fd = fd;
    frame.extended = (tag & kTagStandard) == 0;
    const std::uint8_t kind = static_cast<std::uint8_t>(tag % 20);
    if (kind == 0) {
      frame.id = input.options.HeaderId();
    } else if (kind == 1) {
      frame.id = input.options.PaddingId();
    } else if (kind < kTagForeign) {
      frame.id = *input.options.TlvId(kind - 2U);
    } else if (kind == kTagForeign) {
      frame.id = kForeignId;
    } else {
      frame.id = input.options.header_id | other_offset;
    }
    if (!frame.extended) frame.id &= io::kCanSffMask;
    frame.len = len;
    const std::size_t available = std::min<std::size_t>(len, bytes.size() - at);
    std::copy_n(bytes.begin() + static_cast<std::ptrdiff_t>(at), available, frame.data.begin());
    at += available;
    input.frames.push_back(frame);
  }
  return input;
}

/// The inverse for frames of `options`' own scheme (for seeds); other frames become foreign.
inline std::vector<std::uint8_t> FormatFuzzInput(const TiCanOptions& options,
                                                 std::span<const io::CanFrame> frames) {
  std::vector<std::uint8_t> bytes;
  bytes.push_back(static_cast<std::uint8_t>((options.mode == TiCanMode::kClassic ? 1 : 0) |
                                            ((options.sensor_offset >> 8) << 1)));
  for (const io::CanFrame& frame : frames) {
    std::uint8_t tag = kTagForeign;
    if (frame.id == options.HeaderId()) {
      tag = 0;
    } else if (frame.id == options.PaddingId()) {
      tag = 1;
    } else {
      for (std::uint32_t type = 0; type <= 15; ++type) {
        if (options.TlvId(type) == frame.id) tag = static_cast<std::uint8_t>(2 + type);
      }
    }
    const auto code = std::find(kLengths.begin(), kLengths.end(), frame.len) - kLengths.begin();
    bytes.push_back(tag);
    bytes.push_back(static_cast<std::uint8_t>(code));
    bytes.insert(bytes.end(), frame.data.begin(), frame.data.begin() + frame.len);
  }
  return bytes;
}

}  // namespace radcal::can::fuzz
