// The TLV list of a TI mmWave packet body (type, length, payload), every bound checked, shared by
// the out-of-box demo's and the People Counting lab's decoders. They differ in one thing: the
// demo's length counts the payload alone, the lab's counts the 8-byte TLV header too.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "little_endian.hpp"
#include "radcal/core/result.hpp"
#include "radcal/ti_mmwave/frame_packet.hpp"

namespace radcal::ti_mmwave::detail {

enum class TlvLength { kPayload, kHeaderAndPayload };

struct Tlv {
  std::uint32_t type = 0;
  /// Offset of the TLV's header in the body, for messages.
  std::size_t offset = 0;
  std::span<const std::uint8_t> payload;
};

struct TlvList {
  std::vector<Tlv> tlvs;
  /// Offset just past the last TLV.
  std::size_t end = 0;
};

/// The `count` TLVs from `offset` on. The error message names the TLV and the bound it broke; the
/// caller prefixes its packet kind. Each TLV needs at least its header, which bounds the loop for
/// a corrupted count.
inline Result<TlvList> WalkTlvs(std::span<const std::uint8_t> body, std::size_t offset,
                                std::uint32_t count, TlvLength length_counts) {
  TlvList list;
  for (std::uint32_t i = 0; i < count; ++i) {
    if (body.size() - offset < kTlvHeaderSize) {
      return Error{ErrorCode::kParseError,
                   "TLV " + std::to_string(i) + " of " + std::to_string(count) + " at offset " +
                       std::to_string(offset) + " overruns totalPacketLen " +
                       std::to_string(body.size())};
    }
    const auto type = Load<std::uint32_t>(body, offset);
    const auto length = Load<std::uint32_t>(body, offset + 4);
    const std::size_t payload_offset = offset + kTlvHeaderSize;
    std::size_t payload_length = length;
    if (length_counts == TlvLength::kPayload) {
      if (length > body.size() - payload_offset) {
        return Error{ErrorCode::kParseError,
                     "TLV type " + std::to_string(type) + " at offset " + std::to_string(offset) +
                         " has length " + std::to_string(length) + ", beyond totalPacketLen " +
                         std::to_string(body.size())};
      }
    } else {
      if (length < kTlvHeaderSize || length > body.size() - offset) {
        return Error{ErrorCode::kParseError, "TLV type " + std::to_string(type) + " at offset " +
                                                 std::to_string(offset) + " has length " +
                                                 std::to_string(length) +
                                                 " (it includes its 8-byte header; packet has " +
                                                 std::to_string(body.size()) + " bytes)"};
      }
      payload_length = length - kTlvHeaderSize;
    }
    list.tlvs.push_back({type, offset, body.subspan(payload_offset, payload_length)});
    offset = payload_offset + payload_length;
  }
  list.end = offset;
  return list;
}

}  // namespace radcal::ti_mmwave::detail
