#include "radcal/can/ti_can_encoder.hpp"

#include <algorithm>
#include <cassert>
#include <cstring>
#include <string>

#include "radcal/ti_mmwave/frame_packet.hpp"

namespace radcal::can {
namespace {

std::uint32_t LoadU32(std::span<const std::uint8_t> bytes, std::size_t offset) {
  return static_cast<std::uint32_t>(bytes[offset]) |
         (static_cast<std::uint32_t>(bytes[offset + 1]) << 8) |
         (static_cast<std::uint32_t>(bytes[offset + 2]) << 16) |
         (static_cast<std::uint32_t>(bytes[offset + 3]) << 24);
}

/// Appends the frames of one segment: full frames, then the remainder rounded up and filled.
void AppendSegment(std::span<const std::uint8_t> segment, std::uint32_t id,
                   const TiCanOptions& options, std::vector<io::CanFrame>& frames) {
  std::size_t offset = 0;
  while (offset < segment.size()) {
    const std::size_t remaining = segment.size() - offset;
    io::CanFrame frame;
    frame.id = id;
    frame.extended = true;
    frame.fd = options.mode == TiCanMode::kFd;
    frame.fd_flags = frame.fd ? options.fd_flags : 0;
    frame.len = SegmentFrameLength(remaining, options.mode);
    const std::size_t chunk = std::min<std::size_t>(remaining, frame.len);
    std::copy_n(segment.begin() + static_cast<std::ptrdiff_t>(offset), chunk, frame.data.begin());
    std::fill(frame.data.begin() + static_cast<std::ptrdiff_t>(chunk),
              frame.data.begin() + frame.len, options.fill_byte);
    frames.push_back(frame);
    offset += chunk;
  }
}

}  // namespace

Result<std::vector<io::CanFrame>> EncodeTiCanFrames(std::span<const std::uint8_t> packet,
                                                    const TiCanOptions& options) {
  assert(options.IsValid());
  Result<ti_mmwave::FrameHeader> header = ti_mmwave::DecodeFrameHeader(packet);
  if (!header.ok()) return header.error();
  const std::size_t total = header->total_packet_len;
  if (packet.size() < total) {
    return Error{ErrorCode::kParseError, "packet of " + std::to_string(packet.size()) +
                                             " bytes is shorter than its totalPacketLen " +
                                             std::to_string(total)};
  }
  packet = packet.first(total);

  std::vector<io::CanFrame> frames;
  AppendSegment(packet.first(header->header_size), options.HeaderId(), options, frames);
  std::size_t offset = header->header_size;
  for (std::uint32_t index = 0; index < header->num_tlvs; ++index) {
    if (total - offset < ti_mmwave::kTlvHeaderSize) {
      return Error{ErrorCode::kParseError, "TLV " + std::to_string(index) + " header at offset " +
                                               std::to_string(offset) +
                                               " overruns totalPacketLen " + std::to_string(total)};
    }
    const std::uint32_t type = LoadU32(packet, offset);
    const std::uint32_t length = LoadU32(packet, offset + 4);
    const std::optional<std::uint32_t> id = options.TlvId(type);
    if (!id) {
      return Error{ErrorCode::kUnsupported, "TLV type " + std::to_string(type) +
                                                " has no CAN identifier (max_tlv_type " +
                                                std::to_string(options.max_tlv_type) + ")"};
    }
    if (length > total - offset - ti_mmwave::kTlvHeaderSize) {
      return Error{ErrorCode::kParseError, "TLV " + std::to_string(index) + " (type " +
                                               std::to_string(type) + ") of length " +
                                               std::to_string(length) + " at offset " +
                                               std::to_string(offset) +
                                               " overruns totalPacketLen " + std::to_string(total)};
    }
    AppendSegment(packet.subspan(offset, ti_mmwave::kTlvHeaderSize), *id, options, frames);
    offset += ti_mmwave::kTlvHeaderSize;
    AppendSegment(packet.subspan(offset, length), *id, options, frames);
    offset += length;
  }
  AppendSegment(packet.subspan(offset), options.PaddingId(), options, frames);
  return frames;
}

Result<std::vector<io::CandumpRecord>> EncodeTiCanRecords(std::span<const std::uint8_t> packet,
                                                          const TiCanOptions& options,
                                                          Timestamp first_stamp, Duration spacing,
                                                          std::string_view interface) {
  Result<std::vector<io::CanFrame>> frames = EncodeTiCanFrames(packet, options);
  if (!frames.ok()) return frames.error();
  std::vector<io::CandumpRecord> records;
  records.reserve(frames->size());
  Timestamp stamp = first_stamp;
  for (const io::CanFrame& frame : *frames) {
    records.push_back({stamp, std::string(interface), frame});
    stamp += spacing;
  }
  return records;
}

}  // namespace radcal::can
