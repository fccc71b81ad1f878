#include "radcal/ti_mmwave/people_counting_packet.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <string>

#include "little_endian.hpp"
#include "radcal/ti_mmwave/frame_packet.hpp"
#include "tlv_walk.hpp"

namespace radcal::ti_mmwave {
namespace {

using detail::Load;
using detail::Tlv;
using detail::TlvLength;
using detail::TlvList;
using detail::WalkTlvs;

constexpr std::size_t kUnitsSize = 5 * sizeof(float);
constexpr std::size_t kCompressedPointSize = 8;
constexpr std::size_t kTargetSize = 112;

Error ParseError(std::string message) {
  return Error{ErrorCode::kParseError, "TI people-counting packet: " + std::move(message)};
}

Status DecodeCompressedPoints(std::span<const std::uint8_t> payload, std::size_t offset,
                              RadarFrame& frame) {
  if (payload.size() < kUnitsSize || (payload.size() - kUnitsSize) % kCompressedPointSize != 0) {
    return ParseError("point TLV at offset " + std::to_string(offset) + " has payload length " +
                      std::to_string(payload.size()) + ", not 20 + 8 N");
  }
  const float elevation_unit_rad = Load<float>(payload, 0);
  const float azimuth_unit_rad = Load<float>(payload, 4);
  const float doppler_unit_mps = Load<float>(payload, 8);
  const float range_unit_m = Load<float>(payload, 12);
  const float snr_unit_db = Load<float>(payload, 16);
  const std::size_t count = (payload.size() - kUnitsSize) / kCompressedPointSize;
  frame.points.resize(count);
  for (std::size_t i = 0; i < count; ++i) {
    const std::size_t base = kUnitsSize + i * kCompressedPointSize;
    const float elevation_rad =
        static_cast<float>(Load<std::int8_t>(payload, base)) * elevation_unit_rad;
    const float azimuth_rad =
        static_cast<float>(Load<std::int8_t>(payload, base + 1)) * azimuth_unit_rad;
    const float range_m = static_cast<float>(Load<std::uint16_t>(payload, base + 4)) * range_unit_m;
    RadarPoint& point = frame.points[i];
    const float horizontal_m = range_m * std::cos(elevation_rad);
    point.x_m = horizontal_m * std::sin(azimuth_rad);
    point.y_m = horizontal_m * std::cos(azimuth_rad);
    point.z_m = range_m * std::sin(elevation_rad);
    point.doppler_mps =
        static_cast<float>(Load<std::int16_t>(payload, base + 2)) * doppler_unit_mps;
    point.snr_db = static_cast<float>(Load<std::uint16_t>(payload, base + 6)) * snr_unit_db;
    point.noise_db = 0;
  }
  return Status::Ok();
}

Status DecodeTargets(std::span<const std::uint8_t> payload, std::size_t offset,
                     std::vector<TrackedTarget>& targets) {
  if (payload.size() % kTargetSize != 0) {
    return ParseError("target TLV at offset " + std::to_string(offset) + " has payload length " +
                      std::to_string(payload.size()) + ", not a multiple of 112");
  }
  targets.resize(payload.size() / kTargetSize);
  for (std::size_t i = 0; i < targets.size(); ++i) {
    const std::size_t base = i * kTargetSize;
    TrackedTarget& target = targets[i];
    target.track_id = Load<std::uint32_t>(payload, base);
    for (std::size_t axis = 0; axis < 3; ++axis) {
      target.position_m[axis] = Load<float>(payload, base + 4 + 4 * axis);
      target.velocity_mps[axis] = Load<float>(payload, base + 16 + 4 * axis);
      target.acceleration_mps2[axis] = Load<float>(payload, base + 28 + 4 * axis);
    }
    // 40: error covariance ec[16], 104: gating gain g, 108: confidence.
    target.confidence = Load<float>(payload, base + 108);
  }
  return Status::Ok();
}

}  // namespace

bool PeopleCountingChecksumOk(std::span<const std::uint8_t> header_bytes) {
  assert(header_bytes.size() >= kPeopleCountingHeaderSize);
  std::uint32_t sum = 0;
  for (std::size_t i = 0; i < kPeopleCountingHeaderSize; i += 2) {
    sum += Load<std::uint16_t>(header_bytes, i);
  }
  // 24 words sum to < 2^21: two folds bring every carry back into 16 bits.
  sum = (sum & 0xFFFFU) + (sum >> 16);
  sum = (sum & 0xFFFFU) + (sum >> 16);
  return sum == 0xFFFFU;
}

Result<PeopleCountingHeader> DecodePeopleCountingHeader(std::span<const std::uint8_t> bytes) {
  if (bytes.size() < kPeopleCountingHeaderSize) {
    return ParseError("header needs 48 bytes, got " + std::to_string(bytes.size()));
  }
  if (!std::equal(kMagicWord.begin(), kMagicWord.end(), bytes.begin())) {
    return ParseError("packet does not start with the magic word");
  }
  PeopleCountingHeader header;
  header.version = Load<std::uint32_t>(bytes, 8);
  header.total_packet_len = Load<std::uint32_t>(bytes, 12);
  header.platform = Load<std::uint32_t>(bytes, 16);
  header.frame_number = Load<std::uint32_t>(bytes, 20);
  header.sub_frame_number = Load<std::uint32_t>(bytes, 24);
  header.chirp_processing_margin = Load<std::uint32_t>(bytes, 28);
  header.frame_processing_time_us = Load<std::uint32_t>(bytes, 32);
  header.tracking_processing_time_us = Load<std::uint32_t>(bytes, 36);
  header.uart_sending_time_us = Load<std::uint32_t>(bytes, 40);
  header.num_tlvs = Load<std::uint16_t>(bytes, 44);
  header.checksum = Load<std::uint16_t>(bytes, 46);
  if (!PeopleCountingChecksumOk(bytes)) {
    return ParseError("header checksum mismatch in frame " + std::to_string(header.frame_number));
  }
  if (header.total_packet_len < kPeopleCountingHeaderSize) {
    return ParseError("totalPacketLen " + std::to_string(header.total_packet_len) +
                      " is shorter than the 48-byte header");
  }
  return header;
}

Result<DecodedPeopleCountingPacket> DecodePeopleCountingPacket(
    std::span<const std::uint8_t> packet) {
  Result<PeopleCountingHeader> header = DecodePeopleCountingHeader(packet);
  if (!header) return header.error();
  DecodedPeopleCountingPacket decoded;
  decoded.header = *header;
  decoded.frame.frame_number = header->frame_number;
  if (packet.size() < header->total_packet_len) {
    return ParseError("frame " + std::to_string(header->frame_number) + " announces " +
                      std::to_string(header->total_packet_len) + " bytes, got " +
                      std::to_string(packet.size()));
  }
  const std::span<const std::uint8_t> body = packet.first(header->total_packet_len);
  Result<TlvList> walked =
      WalkTlvs(body, kPeopleCountingHeaderSize, header->num_tlvs, TlvLength::kHeaderAndPayload);
  if (!walked) return ParseError(walked.error().message);
  for (const Tlv& tlv : walked->tlvs) {
    decoded.tlv_types.push_back(tlv.type);
    Status status = Status::Ok();
    if (tlv.type == people_counting_tlv_type::kCompressedPoints) {
      status = DecodeCompressedPoints(tlv.payload, tlv.offset, decoded.frame);
    } else if (tlv.type == people_counting_tlv_type::kTargets) {
      status = DecodeTargets(tlv.payload, tlv.offset, decoded.targets);
    } else if (tlv.type == people_counting_tlv_type::kTargetIndex) {
      decoded.target_index.assign(tlv.payload.begin(), tlv.payload.end());
    }
    if (!status) return status.error();
  }
  if (walked->end != body.size()) {
    return ParseError("frame " + std::to_string(header->frame_number) + ": TLVs end at " +
                      std::to_string(walked->end) + " but totalPacketLen is " +
                      std::to_string(body.size()));
  }
  return decoded;
}

}  // namespace radcal::ti_mmwave
