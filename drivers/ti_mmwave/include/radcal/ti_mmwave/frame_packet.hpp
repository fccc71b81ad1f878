// The TI mmWave frame packet: one radar frame as the out-of-box demo firmware sends it.
//
// Every transport (UART, the CAN-FD scheme of the automotive labs, a replayed capture) carries the
// same packet: a fixed header that starts with the magic word 02 01 04 03 06 05 08 07, then
// num_tlvs type-length-value blocks, then padding up to a multiple of 32 bytes whose content the
// firmware leaves undefined. All fields are little-endian.
//
//   header (SDK 2.x/3.x, 40 bytes): magic[8], version, total_packet_len (header + TLVs + padding),
//     platform, frame_number, time_cpu_cycles, num_detected_obj, num_tlvs, sub_frame_number (u32).
//   header (xwr14xx and SDK 1.x, 36 bytes): the same without sub_frame_number.
//   TLV header: {u32 type, u32 length}; length counts the payload only.
//
// Point TLV (type 1) has two layouts, selected by the SDK major version (version >> 24):
//   - SDK 3.x: N x {float x, y, z, velocity}; the side-info TLV 7 adds N x {int16 snr, int16 noise}
//     in 0.1 dB, in the same order.
//   - SDK 1.x/2.x: a descriptor {u16 num_obj, u16 xyz_q_format} then N x {u16 range_idx,
//     int16 doppler_idx, u16 peak_val, int16 x, y, z}; position = value / 2^xyz_q_format. The
//     Doppler bin carries no velocity scale in the packet (it depends on the chirp profile), so
//     doppler_mps is 0 for these packets; they have no TLV 7 either.
// A point without side info (SDK 1.x/2.x, or an SDK 3.x packet without TLV 7) has snr_db and
// noise_db = 0. Every other TLV type is skipped by its length and only reported in tlv_types.
//
// Firmware quirk: a frame without detections still carries a type-1 TLV of length 0 and no TLV 7.
//
// Decoding is strict: a packet whose TLVs do not exactly fill the announced length up to less than
// one 32-byte padding block, whose point count disagrees between TLV 1, TLV 7 and the header (the
// header count is checked only when TLV 1 is present: labs such as vital signs reuse the field), or
// that is shorter than it announces, is an error. This strictness is what lets the stream decoders
// detect packets truncated by transport loss.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "radcal/core/radar_frame.hpp"
#include "radcal/core/result.hpp"

namespace radcal::ti_mmwave {

inline constexpr std::array<std::uint8_t, 8> kMagicWord{0x02, 0x01, 0x04, 0x03,
                                                        0x06, 0x05, 0x08, 0x07};
inline constexpr std::size_t kHeaderSizeSdk3 = 40;
inline constexpr std::size_t kHeaderSizeSdk1 = 36;
inline constexpr std::size_t kTlvHeaderSize = 8;
/// The firmware pads every packet to a multiple of this many bytes.
inline constexpr std::size_t kPacketAlignment = 32;

/// TLV types of the out-of-box demo (SDK 3.x numbering).
namespace tlv_type {
inline constexpr std::uint32_t kDetectedPoints = 1;
inline constexpr std::uint32_t kRangeProfile = 2;
inline constexpr std::uint32_t kNoiseProfile = 3;
inline constexpr std::uint32_t kAzimuthStaticHeatMap = 4;
inline constexpr std::uint32_t kRangeDopplerHeatMap = 5;
inline constexpr std::uint32_t kStats = 6;
inline constexpr std::uint32_t kDetectedPointsSideInfo = 7;
inline constexpr std::uint32_t kAzimuthElevationStaticHeatMap = 8;
inline constexpr std::uint32_t kTemperatureStats = 9;
}  // namespace tlv_type

struct FrameHeader {
  std::uint32_t version = 0;
  std::uint32_t total_packet_len = 0;
  std::uint32_t platform = 0;
  std::uint32_t frame_number = 0;
  std::uint32_t time_cpu_cycles = 0;
  std::uint32_t num_detected_obj = 0;
  std::uint32_t num_tlvs = 0;
  std::uint32_t sub_frame_number = 0;  // 0 for 36-byte headers, which lack the field
  std::size_t header_size = 0;         // kHeaderSizeSdk3 or kHeaderSizeSdk1

  friend bool operator==(const FrameHeader&, const FrameHeader&) = default;
};

/// True for SDK 1.x/2.x packets, whose TLV 1 holds Q-format integers instead of floats.
constexpr bool UsesQFormatPoints(std::uint32_t version) {
  return (version >> 24) < 3;
}

/// Header size implied by the first fields: 36 bytes for SDK 1.x and for the xwr14xx platforms
/// (0xA14xx), whose demo never had sub-frames; 40 bytes otherwise.
std::size_t HeaderSizeFor(std::uint32_t version, std::uint32_t platform);

/// Bytes needed before DecodeFrameHeader can decide: the longer header.
inline constexpr std::size_t kHeaderProbeSize = kHeaderSizeSdk3;

/// Decodes the header at the start of `bytes` (which must hold at least the header: 36 or 40
/// bytes). Errors (kParseError): no magic word, too few bytes, total_packet_len shorter than the
/// header or not a multiple of kPacketAlignment.
Result<FrameHeader> DecodeFrameHeader(std::span<const std::uint8_t> bytes);

/// SNR and noise of TLV 7 are int16 in 0.1 dB; this is the one conversion every decoder uses, so
/// that encode -> decode is bit-exact.
inline float DecibelsFromTenths(std::int16_t tenths_db) {
  return static_cast<float>(tenths_db) * 0.1F;
}

/// The encoder's side of it: nearest 0.1 dB, saturated to int16 (NaN -> the minimum).
/// DecibelsFromTenths(TenthsFromDecibels(x)) is what a TI sensor can report for x.
std::int16_t TenthsFromDecibels(float value_db);

struct DecodedPacket {
  FrameHeader header;
  /// frame_number from the header and the points; stamp is left at 0 (the transport knows when the
  /// bytes arrived, the packet does not).
  RadarFrame frame;
  /// Every TLV type in packet order, including the skipped ones.
  std::vector<std::uint32_t> tlv_types;
  /// True when TLV 7 was present (points carry snr_db/noise_db).
  bool has_side_info = false;
};

/// Decodes one complete packet that starts with the magic word (header, TLVs, padding). Bytes after
/// total_packet_len are ignored, so a caller may pass a buffer that holds more. Errors
/// (kParseError) with the offending offset and value on anything malformed (see the header
/// comment).
Result<DecodedPacket> DecodeFramePacket(std::span<const std::uint8_t> packet);

struct PacketEncodeOptions {
  std::uint32_t version = 0x03060000;  // SDK 3.6.0.0; must be an SDK 3.x version (asserted)
  std::uint32_t platform = 0xA1843;    // AWR1843
  std::uint32_t time_cpu_cycles = 0;
  std::uint32_t sub_frame_number = 0;
  /// The firmware leaves the padding undefined: the SDK 2.0 capture shows 0x0F throughout, the
  /// SDK 3.3 capture leftover memory. 0x0F makes encoded streams look like the former.
  std::uint8_t padding_byte = 0x0F;
};

/// Encodes an SDK 3.x packet of one frame: 40-byte header, TLV 1 (always, with length 0 for a frame
/// without points, as the firmware does), TLV 7 when the frame has points, padding to a multiple of
/// 32 bytes. Positions and Doppler are written bit-exactly; snr_db and noise_db are rounded to 0.1
/// dB and saturated to the int16 range. The frame's stamp is not part of the packet.
std::vector<std::uint8_t> EncodeFramePacket(const RadarFrame& frame,
                                            const PacketEncodeOptions& options = {});

}  // namespace radcal::ti_mmwave
