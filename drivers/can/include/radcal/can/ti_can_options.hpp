// The TI CAN scheme: how the automotive labs of TI mmWave radars cut one frame packet into CAN
// frames, and the options that name its identifiers.
//
// TI publishes no standard for point clouds over CAN. Its automotive labs (object data over CAN,
// medium range radar) send the same packet as the UART (see radcal/ti_mmwave/frame_packet.hpp:
// header, TLVs, padding to a multiple of 32 bytes) as a sequence of "segments", each on its own
// 29-bit extended identifier, in packet order:
//
//   segment                         identifier            bytes
//   frame header                    header_id   (0xC1)    40 (36 for xwr14xx/SDK 1.x headers)
//   per TLV: its TLV header         tlv_id_base + type    8  {u32 type, u32 length}
//            then its payload       tlv_id_base + type    length (absent when length is 0)
//   packet padding                  padding_id  (0xB1)    totalPacketLen - header - TLVs (absent if
//   0)
//
// (0xD1 carries the detected points, 0xD7 their side info, 0xD2.. the other TLV types.) A segment
// is cut into frames of the mode's capacity (64 bytes for CAN FD, 8 for Classical CAN) and a
// remainder frame. CAN FD can only carry 0..8, 12, 16, 20, 24, 32, 48 or 64 bytes, so the TI
// CAN-FD driver rounds the remainder up to the next valid length and fills the gap with 0xCC: the
// 40-byte header travels as one 48-byte frame. Classical frames carry any length up to 8, so the
// remainder is sent as it is. When several radars share a bus, each ORs its sensor offset
// (0x000..0x700 in steps of 0x100) into every identifier.
//
// There is no sequence counter and no checksum beyond the CAN CRC: a receiver reassembles from the
// order of the identifiers and the lengths the packet announces (totalPacketLen, numTLVs and each
// TLV length), see ti_can_reassembler.hpp.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "radcal/can/can_id_filter.hpp"
#include "radcal/io/can_frame.hpp"

namespace radcal::can {

enum class TiCanMode {
  kFd,       // CAN FD frames of up to 64 bytes, remainders rounded up to a valid FD length
  kClassic,  // Classical CAN frames of up to 8 bytes
};

const char* ToString(TiCanMode mode);

struct TiCanOptions {
  TiCanMode mode = TiCanMode::kFd;
  /// Identifier of the frame header segment.
  std::uint32_t header_id = 0xC1;
  /// A TLV of type t travels on tlv_id_base + t, for t in 0..max_tlv_type.
  std::uint32_t tlv_id_base = 0xD0;
  /// Largest TLV type that has an identifier (the out-of-box demo uses 1..10). A packet with a
  /// larger type cannot be encoded; on reception its frames are foreign.
  std::uint32_t max_tlv_type = 0x0F;
  /// Identifier of the packet padding segment.
  std::uint32_t padding_id = 0xB1;
  /// This sensor's offset, ORed into every identifier; must lie inside sensor_offset_mask.
  std::uint32_t sensor_offset = 0x000;
  /// The identifier bits that carry sensor offsets (0x700: eight radars, 0x000..0x700). Frames of
  /// the scheme with another offset belong to another radar.
  std::uint32_t sensor_offset_mask = 0x700;
  /// Fill of the bytes by which a remainder frame is rounded up (CAN FD only).
  std::uint8_t fill_byte = 0xCC;
  /// CAN FD flags written on encoded frames: bit rate switch and the FD format bit that current
  /// kernels report (candump logs "##5"). The reassembler ignores flags.
  std::uint8_t fd_flags = io::kCanFdBrs | io::kCanFdFdf;
  /// Largest totalPacketLen the reassembler accepts; a header announcing more is rejected before
  /// any memory is committed to it. The biggest out-of-box TLVs (heat maps) stay below 64 KiB.
  std::size_t max_packet_bytes = 256 * 1024;

  /// Checks every field and the identifiers they imply: all 29-bit, pairwise distinct, clear of
  /// the offset bits; offset inside the mask; fd_flags only bits 0..2; max_packet_bytes at least
  /// one header. On failure writes every problem to `why` (if not null), separated by "; ".
  bool IsValid(std::string* why = nullptr) const;

  /// One line "mode=fd header_id=0xC1 ..." for logs.
  std::string ToString() const;

  /// Largest payload of one frame: 64 (FD) or 8 (classic).
  std::size_t FrameCapacity() const { return mode == TiCanMode::kFd ? 64 : 8; }

  /// Identifiers of this sensor, with the offset ORed in.
  std::uint32_t HeaderId() const { return header_id | sensor_offset; }
  std::uint32_t PaddingId() const { return padding_id | sensor_offset; }
  /// std::nullopt for a type above max_tlv_type.
  std::optional<std::uint32_t> TlvId(std::uint32_t type) const;

  /// Kernel filters that pass the scheme's identifiers: of this sensor only, or of every sensor
  /// offset (for a recorder that captures all radars on the bus).
  std::vector<CanIdFilter> Filters(bool all_sensors) const;
};

/// The length of the frame that carries the next bytes of a segment when `remaining` bytes of it
/// are still to be sent (remaining > 0): the capacity, or the remainder (rounded up to a valid CAN
/// FD length in FD mode). Encoder and reassembler share this rule.
std::uint8_t SegmentFrameLength(std::size_t remaining, TiCanMode mode);

/// The smallest valid CAN FD payload length >= len (len <= 64).
std::uint8_t RoundUpToCanFdLength(std::size_t len);

}  // namespace radcal::can
