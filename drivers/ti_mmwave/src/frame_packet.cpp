#include "radcal/ti_mmwave/frame_packet.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "little_endian.hpp"
#include "tlv_walk.hpp"

namespace radcal::ti_mmwave {
namespace {

using detail::Load;
using detail::Tlv;
using detail::TlvLength;
using detail::TlvList;
using detail::WalkTlvs;

constexpr std::size_t kPointSizeSdk3 = 16;     // float x, y, z, velocity
constexpr std::size_t kSideInfoSize = 4;       // int16 snr, noise
constexpr std::size_t kQFormatDescriptor = 4;  // u16 num_obj, u16 xyz_q_format
constexpr std::size_t kPointSizeQFormat = 12;  // u16 range, i16 doppler, u16 peak, i16 x, y, z

Error ParseError(std::string message) {
  return Error{ErrorCode::kParseError, "TI frame packet: " + std::move(message)};
}

std::string Hex(std::uint32_t value) {
  char text[11];
  std::snprintf(text, sizeof text, "0x%08x", value);
  return text;
}

Status DecodeFloatPoints(std::span<const std::uint8_t> payload, std::size_t offset,
                         RadarFrame& frame) {
  if (payload.size() % kPointSizeSdk3 != 0) {
    return ParseError("point TLV at offset " + std::to_string(offset) + " has length " +
                      std::to_string(payload.size()) + ", not a multiple of 16");
  }
  frame.points.resize(payload.size() / kPointSizeSdk3);
  for (std::size_t i = 0; i < frame.points.size(); ++i) {
    RadarPoint& point = frame.points[i];
    const std::size_t base = i * kPointSizeSdk3;
    point.x_m = Load<float>(payload, base);
    point.y_m = Load<float>(payload, base + 4);
    point.z_m = Load<float>(payload, base + 8);
    point.doppler_mps = Load<float>(payload, base + 12);
  }
  return Status::Ok();
}

Status DecodeQFormatPoints(std::span<const std::uint8_t> payload, std::size_t offset,
                           RadarFrame& frame) {
  if (payload.size() < kQFormatDescriptor) {
    // The zero-object quirk in the Q-format layout: no descriptor at all.
    if (payload.empty()) return Status::Ok();
    return ParseError("Q-format point TLV at offset " + std::to_string(offset) + " has length " +
                      std::to_string(payload.size()) + ", shorter than its descriptor");
  }
  const auto num_obj = Load<std::uint16_t>(payload, 0);
  const auto q_format = Load<std::uint16_t>(payload, 2);
  if (payload.size() != kQFormatDescriptor + std::size_t{num_obj} * kPointSizeQFormat) {
    return ParseError("Q-format point TLV at offset " + std::to_string(offset) + " announces " +
                      std::to_string(num_obj) + " points but has length " +
                      std::to_string(payload.size()));
  }
  if (q_format > 30) {
    return ParseError("Q-format point TLV at offset " + std::to_string(offset) +
                      " has xyzQFormat " + std::to_string(q_format));
  }
  const float scale = 1.0F / static_cast<float>(1U << q_format);
  frame.points.resize(num_obj);
  for (std::size_t i = 0; i < frame.points.size(); ++i) {
    RadarPoint& point = frame.points[i];
    const std::size_t base = kQFormatDescriptor + i * kPointSizeQFormat;
    point.x_m = static_cast<float>(Load<std::int16_t>(payload, base + 6)) * scale;
    point.y_m = static_cast<float>(Load<std::int16_t>(payload, base + 8)) * scale;
    point.z_m = static_cast<float>(Load<std::int16_t>(payload, base + 10)) * scale;
  }
  return Status::Ok();
}

}  // namespace

std::int16_t TenthsFromDecibels(float value_db) {
  const float tenths = std::round(value_db * 10.0F);
  constexpr auto kMin = std::numeric_limits<std::int16_t>::min();
  constexpr auto kMax = std::numeric_limits<std::int16_t>::max();
  if (!(tenths > static_cast<float>(kMin))) return kMin;  // also NaN
  if (tenths > static_cast<float>(kMax)) return kMax;
  return static_cast<std::int16_t>(tenths);
}

std::size_t HeaderSizeFor(std::uint32_t version, std::uint32_t platform) {
  const bool sdk1 = (version >> 24) < 2;
  const bool xwr14xx = (platform >> 8) == 0xA14;
  return sdk1 || xwr14xx ? kHeaderSizeSdk1 : kHeaderSizeSdk3;
}

Result<FrameHeader> DecodeFrameHeader(std::span<const std::uint8_t> bytes) {
  if (bytes.size() < kHeaderSizeSdk1) {
    return ParseError("header needs at least " + std::to_string(kHeaderSizeSdk1) + " bytes, got " +
                      std::to_string(bytes.size()));
  }
  if (!std::equal(kMagicWord.begin(), kMagicWord.end(), bytes.begin())) {
    return ParseError("packet does not start with the magic word");
  }
  FrameHeader header;
  header.version = Load<std::uint32_t>(bytes, 8);
  header.total_packet_len = Load<std::uint32_t>(bytes, 12);
  header.platform = Load<std::uint32_t>(bytes, 16);
  header.frame_number = Load<std::uint32_t>(bytes, 20);
  header.time_cpu_cycles = Load<std::uint32_t>(bytes, 24);
  header.num_detected_obj = Load<std::uint32_t>(bytes, 28);
  header.num_tlvs = Load<std::uint32_t>(bytes, 32);
  header.header_size = HeaderSizeFor(header.version, header.platform);
  if (header.header_size == kHeaderSizeSdk3) {
    if (bytes.size() < kHeaderSizeSdk3) {
      return ParseError("header of version " + Hex(header.version) + " needs 40 bytes, got " +
                        std::to_string(bytes.size()));
    }
    header.sub_frame_number = Load<std::uint32_t>(bytes, 36);
  }
  if (header.total_packet_len < header.header_size) {
    return ParseError("totalPacketLen " + std::to_string(header.total_packet_len) +
                      " is shorter than the " + std::to_string(header.header_size) +
                      "-byte header");
  }
  if (header.total_packet_len % kPacketAlignment != 0) {
    return ParseError("totalPacketLen " + std::to_string(header.total_packet_len) +
                      " is not a multiple of " + std::to_string(kPacketAlignment));
  }
  return header;
}

Result<DecodedPacket> DecodeFramePacket(std::span<const std::uint8_t> packet) {
  Result<FrameHeader> header = DecodeFrameHeader(packet);
  if (!header) return header.error();
  DecodedPacket decoded;
  decoded.header = *header;
  decoded.frame.frame_number = header->frame_number;
  if (packet.size() < header->total_packet_len) {
    return ParseError("frame " + std::to_string(header->frame_number) + " announces " +
                      std::to_string(header->total_packet_len) + " bytes, got " +
                      std::to_string(packet.size()));
  }
  const std::span<const std::uint8_t> body = packet.first(header->total_packet_len);
  const bool q_format = UsesQFormatPoints(header->version);
  bool has_points = false;
  Result<TlvList> walked =
      WalkTlvs(body, header->header_size, header->num_tlvs, TlvLength::kPayload);
  if (!walked) return ParseError(walked.error().message);
  const Tlv* side_info = nullptr;
  for (const Tlv& tlv : walked->tlvs) {
    decoded.tlv_types.push_back(tlv.type);
    if (tlv.type == tlv_type::kDetectedPoints) {
      if (has_points) return ParseError("second point TLV at offset " + std::to_string(tlv.offset));
      has_points = true;
      Status status = q_format ? DecodeQFormatPoints(tlv.payload, tlv.offset, decoded.frame)
                               : DecodeFloatPoints(tlv.payload, tlv.offset, decoded.frame);
      if (!status) return status.error();
    } else if (tlv.type == tlv_type::kDetectedPointsSideInfo && !q_format) {
      if (side_info != nullptr) {
        return ParseError("second side-info TLV at offset " + std::to_string(tlv.offset));
      }
      if (tlv.payload.size() % kSideInfoSize != 0) {
        return ParseError("side-info TLV at offset " + std::to_string(tlv.offset) + " has length " +
                          std::to_string(tlv.payload.size()) + ", not a multiple of 4");
      }
      side_info = &tlv;
    }
  }
  if (body.size() - walked->end >= kPacketAlignment) {
    return ParseError("frame " + std::to_string(header->frame_number) + ": TLVs end at " +
                      std::to_string(walked->end) + " but totalPacketLen is " +
                      std::to_string(body.size()) + ", more than one padding block");
  }
  if (has_points && decoded.frame.points.size() != header->num_detected_obj) {
    return ParseError("frame " + std::to_string(header->frame_number) + ": header announces " +
                      std::to_string(header->num_detected_obj) + " objects, point TLV holds " +
                      std::to_string(decoded.frame.points.size()));
  }
  if (side_info != nullptr) {
    const std::size_t side_info_count = side_info->payload.size() / kSideInfoSize;
    if (side_info_count != decoded.frame.points.size()) {
      return ParseError("frame " + std::to_string(header->frame_number) + ": side-info TLV has " +
                        std::to_string(side_info_count) + " entries for " +
                        std::to_string(decoded.frame.points.size()) + " points");
    }
    // Applied once both are known: TLV 7 may precede TLV 1 in principle.
    decoded.has_side_info = true;
    for (std::size_t k = 0; k < decoded.frame.points.size(); ++k) {
      decoded.frame.points[k].snr_db =
          DecibelsFromTenths(Load<std::int16_t>(side_info->payload, k * kSideInfoSize));
      decoded.frame.points[k].noise_db =
          DecibelsFromTenths(Load<std::int16_t>(side_info->payload, k * kSideInfoSize + 2));
    }
  }
  return decoded;
}

std::vector<std::uint8_t> EncodeFramePacket(const RadarFrame& frame,
                                            const PacketEncodeOptions& options) {
  assert(!UsesQFormatPoints(options.version));
  const std::size_t num_points = frame.points.size();
  const bool side_info = num_points > 0;
  const std::size_t used = kHeaderSizeSdk3 + kTlvHeaderSize + num_points * kPointSizeSdk3 +
                           (side_info ? kTlvHeaderSize + num_points * kSideInfoSize : 0);
  const std::size_t total = (used + kPacketAlignment - 1) / kPacketAlignment * kPacketAlignment;
  assert(total <= std::numeric_limits<std::uint32_t>::max());

  std::vector<std::uint8_t> out;
  out.reserve(total);
  const auto put = [&out](auto value) { detail::Append(out, value); };
  for (const std::uint8_t byte : kMagicWord) out.push_back(byte);
  put(options.version);
  put(static_cast<std::uint32_t>(total));
  put(options.platform);
  put(frame.frame_number);
  put(options.time_cpu_cycles);
  put(static_cast<std::uint32_t>(num_points));
  put(side_info ? 2U : 1U);
  put(options.sub_frame_number);

  put(tlv_type::kDetectedPoints);
  put(static_cast<std::uint32_t>(num_points * kPointSizeSdk3));
  for (const RadarPoint& point : frame.points) {
    put(point.x_m);
    put(point.y_m);
    put(point.z_m);
    put(point.doppler_mps);
  }
  if (side_info) {
    put(tlv_type::kDetectedPointsSideInfo);
    put(static_cast<std::uint32_t>(num_points * kSideInfoSize));
    for (const RadarPoint& point : frame.points) {
      put(TenthsFromDecibels(point.snr_db));
      put(TenthsFromDecibels(point.noise_db));
    }
  }
  assert(out.size() == used);
  out.resize(total, options.padding_byte);
  return out;
}

}  // namespace radcal::ti_mmwave
