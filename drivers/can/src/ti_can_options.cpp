#include "radcal/can/ti_can_options.hpp"

#include <array>
#include <cassert>
#include <cstdio>
#include <set>

#include "radcal/ti_mmwave/frame_packet.hpp"

namespace radcal::can {
namespace {

std::string Hex(std::uint32_t value) {
  char text[16];
  std::snprintf(text, sizeof(text), "0x%X", value);
  return text;
}

}  // namespace

const char* ToString(TiCanMode mode) {
  switch (mode) {
    case TiCanMode::kFd:
      return "fd";
    case TiCanMode::kClassic:
      return "classic";
  }
  return "?";
}

bool TiCanOptions::IsValid(std::string* why) const {
  std::vector<std::string> problems;
  if (mode != TiCanMode::kFd && mode != TiCanMode::kClassic) problems.push_back("unknown mode");
  if ((sensor_offset_mask & ~io::kCanEffMask) != 0) {
    problems.push_back("sensor_offset_mask " + Hex(sensor_offset_mask) + " exceeds 29 bits");
  }
  if ((sensor_offset & ~sensor_offset_mask) != 0) {
    problems.push_back("sensor_offset " + Hex(sensor_offset) +
                       " has bits outside sensor_offset_mask " + Hex(sensor_offset_mask));
  }
  if (max_tlv_type > 0xFF) {
    problems.push_back("max_tlv_type " + std::to_string(max_tlv_type) + " above 255");
  }
  // Every base identifier must be a distinct 29-bit value clear of the offset bits; otherwise an
  // offset could turn one sensor's identifier into another's.
  std::set<std::uint32_t> seen;
  auto check_id = [&](const std::string& name, std::uint32_t id) {
    if ((id & ~io::kCanEffMask) != 0) problems.push_back(name + " " + Hex(id) + " exceeds 29 bits");
    if ((id & sensor_offset_mask) != 0) {
      problems.push_back(name + " " + Hex(id) + " overlaps sensor_offset_mask " +
                         Hex(sensor_offset_mask));
    }
    if (!seen.insert(id).second) problems.push_back(name + " " + Hex(id) + " is used twice");
  };
  check_id("header_id", header_id);
  check_id("padding_id", padding_id);
  if (max_tlv_type <= 0xFF && tlv_id_base <= io::kCanEffMask) {
    for (std::uint32_t type = 0; type <= max_tlv_type; ++type) {
      check_id("tlv_id_base + " + std::to_string(type), tlv_id_base + type);
    }
  } else if (tlv_id_base > io::kCanEffMask) {
    problems.push_back("tlv_id_base " + Hex(tlv_id_base) + " exceeds 29 bits");
  }
  if ((fd_flags & ~(io::kCanFdBrs | io::kCanFdEsi | io::kCanFdFdf)) != 0) {
    problems.push_back("fd_flags " + Hex(fd_flags) + " has bits other than BRS, ESI, FDF");
  }
  if (max_packet_bytes < ti_mmwave::kHeaderSizeSdk3) {
    problems.push_back("max_packet_bytes " + std::to_string(max_packet_bytes) +
                       " is smaller than a frame header");
  }
  if (why != nullptr) {
    why->clear();
    for (std::size_t i = 0; i < problems.size(); ++i) *why += (i ? "; " : "") + problems[i];
  }
  return problems.empty();
}

std::string TiCanOptions::ToString() const {
  return std::string("mode=") + can::ToString(mode) + " header_id=" + Hex(header_id) +
         " tlv_id_base=" + Hex(tlv_id_base) + " max_tlv_type=" + std::to_string(max_tlv_type) +
         " padding_id=" + Hex(padding_id) + " sensor_offset=" + Hex(sensor_offset) +
         " sensor_offset_mask=" + Hex(sensor_offset_mask) + " fill_byte=" + Hex(fill_byte) +
         " fd_flags=" + Hex(fd_flags) + " max_packet_bytes=" + std::to_string(max_packet_bytes);
}

std::optional<std::uint32_t> TiCanOptions::TlvId(std::uint32_t type) const {
  if (type > max_tlv_type) return std::nullopt;
  return (tlv_id_base + type) | sensor_offset;
}

std::vector<CanIdFilter> TiCanOptions::Filters(bool all_sensors) const {
  const std::uint32_t mask =
      all_sensors ? (io::kCanEffMask & ~sensor_offset_mask) : io::kCanEffMask;
  std::vector<CanIdFilter> filters;
  filters.push_back({HeaderId(), mask, true});
  filters.push_back({PaddingId(), mask, true});
  for (std::uint32_t type = 0; type <= max_tlv_type; ++type) {
    filters.push_back({*TlvId(type), mask, true});
  }
  return filters;
}

std::uint8_t RoundUpToCanFdLength(std::size_t len) {
  assert(len <= io::kCanFdMaxLen);
  constexpr std::array<std::uint8_t, 8> kFdLengths = {8, 12, 16, 20, 24, 32, 48, 64};
  if (len <= 8) return static_cast<std::uint8_t>(len);
  for (const std::uint8_t valid : kFdLengths) {
    if (valid >= len) return valid;
  }
  return io::kCanFdMaxLen;
}

std::uint8_t SegmentFrameLength(std::size_t remaining, TiCanMode mode) {
  assert(remaining > 0);
  const std::size_t capacity = mode == TiCanMode::kFd ? io::kCanFdMaxLen : io::kCanMaxLen;
  if (remaining >= capacity) return static_cast<std::uint8_t>(capacity);
  return mode == TiCanMode::kFd ? RoundUpToCanFdLength(remaining)
                                : static_cast<std::uint8_t>(remaining);
}

}  // namespace radcal::can
