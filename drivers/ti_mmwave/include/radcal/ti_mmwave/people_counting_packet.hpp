// The packet of TI's 3-D People Counting lab (industrial toolbox 4.x, SDK 3.5): a second framing.
//
// It shares the magic word and the little-endian layout of the out-of-box demo, but not much else:
//   header, 48 bytes: magic[8], u32 version, total_packet_len (header + TLVs, no padding),
//   platform,
//     frame_number, sub_frame_number, chirp_processing_margin, frame_processing_time_us,
//     tracking_processing_time_us, uart_sending_time_us, u16 num_tlvs, u16 checksum.
//   The checksum makes the one's-complement sum of the header's 24 little-endian u16 words 0xFFFF.
//   TLV header {u32 type, u32 length}, and here length INCLUDES the 8-byte TLV header.
//   TLV 6, compressed spherical point cloud: 5 float units {elevation_rad, azimuth_rad,
//   doppler_mps,
//     range_m, snr} then N x {int8 elevation, int8 azimuth, int16 doppler, u16 range, u16 snr};
//     each value times its unit. Cartesian in the TI convention (x right, y boresight, z up):
//     x = r cos(el) sin(az), y = r cos(el) cos(az), z = r sin(el).
//   TLV 7, tracked targets: N x 112 bytes {u32 tid, float pos[3], vel[3], acc[3], ec[16], g,
//     confidence}.
//   TLV 8, target index: one u8 per point OF THE PREVIOUS FRAME (the tracker runs one frame
//   behind),
//     253 = below SNR, 254 = outside the boundary, 255 = not associated; so its length is not
//     checked against this frame's point count.
// The lab states the point SNR in dB after the unit scaling; it has no noise figure, so noise_db =
// 0. There is no CPU cycle counter in this header: only host arrival times stamp these frames.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "radcal/core/radar_frame.hpp"
#include "radcal/core/result.hpp"

namespace radcal::ti_mmwave {

inline constexpr std::size_t kPeopleCountingHeaderSize = 48;

namespace people_counting_tlv_type {
inline constexpr std::uint32_t kCompressedPoints = 6;
inline constexpr std::uint32_t kTargets = 7;
inline constexpr std::uint32_t kTargetIndex = 8;
}  // namespace people_counting_tlv_type

struct PeopleCountingHeader {
  std::uint32_t version = 0;
  std::uint32_t total_packet_len = 0;
  std::uint32_t platform = 0;
  std::uint32_t frame_number = 0;
  std::uint32_t sub_frame_number = 0;
  std::uint32_t chirp_processing_margin = 0;
  std::uint32_t frame_processing_time_us = 0;
  std::uint32_t tracking_processing_time_us = 0;
  std::uint32_t uart_sending_time_us = 0;
  std::uint16_t num_tlvs = 0;
  std::uint16_t checksum = 0;
};

/// One tracked person, in the radar frame (TI convention), SI units.
struct TrackedTarget {
  std::uint32_t track_id = 0;
  std::array<float, 3> position_m{};
  std::array<float, 3> velocity_mps{};
  std::array<float, 3> acceleration_mps2{};
  float confidence = 0;
};

struct DecodedPeopleCountingPacket {
  PeopleCountingHeader header;
  /// Points from TLV 6 (none when it is absent); stamp left at 0.
  RadarFrame frame;
  std::vector<TrackedTarget> targets;
  std::vector<std::uint8_t> target_index;
  std::vector<std::uint32_t> tlv_types;
};

/// True when the first 48 bytes (asserted present) carry a valid header checksum.
bool PeopleCountingChecksumOk(std::span<const std::uint8_t> header_bytes);

/// Decodes the 48-byte header at the start of `bytes`. Errors (kParseError): fewer than 48 bytes,
/// no magic word, a checksum mismatch, total_packet_len shorter than the header.
Result<PeopleCountingHeader> DecodePeopleCountingHeader(std::span<const std::uint8_t> bytes);

/// Decodes one complete packet; bytes after total_packet_len are ignored. Errors (kParseError): a
/// bad header, a TLV whose length is below 8 or overruns the packet, TLVs that do not fill the
/// packet exactly, a TLV 6 or 7 whose payload is not a whole number of entries.
Result<DecodedPeopleCountingPacket> DecodePeopleCountingPacket(
    std::span<const std::uint8_t> packet);

}  // namespace radcal::ti_mmwave
