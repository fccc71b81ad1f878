#include "radcal/can/ti_can_reassembler.hpp"

#include <algorithm>
#include <cassert>
#include <utility>

#include "radcal/ti_mmwave/frame_packet.hpp"

namespace radcal::can {
namespace {

// Header fields read before the header is complete, to learn its size (36 or 40 bytes).
constexpr std::size_t kVersionOffset = 8;
constexpr std::size_t kPlatformOffset = 16;
constexpr std::size_t kSizeFieldsEnd = kPlatformOffset + 4;

std::uint32_t LoadU32(const std::uint8_t* bytes) {
  return static_cast<std::uint32_t>(bytes[0]) | (static_cast<std::uint32_t>(bytes[1]) << 8) |
         (static_cast<std::uint32_t>(bytes[2]) << 16) |
         (static_cast<std::uint32_t>(bytes[3]) << 24);
}

}  // namespace

TiCanReassembler::TiCanReassembler(const TiCanOptions& options) : options_(options) {
  assert(options_.IsValid());
}

TiCanReassembler::Classified TiCanReassembler::Classify(const io::CanFrame& frame) const {
  Classified result;
  if (!frame.extended || frame.rtr || frame.error_frame) return result;
  const std::uint32_t base = frame.id & ~options_.sensor_offset_mask;
  if (base == options_.header_id) {
    result.role = Role::kHeader;
  } else if (base == options_.padding_id) {
    result.role = Role::kPadding;
  } else if (base >= options_.tlv_id_base && base - options_.tlv_id_base <= options_.max_tlv_type) {
    result.role = Role::kTlv;
    result.tlv_type = base - options_.tlv_id_base;
  } else {
    return result;
  }
  if ((frame.id & options_.sensor_offset_mask) != options_.sensor_offset) {
    result.role = Role::kOtherSensor;
  }
  return result;
}

bool TiCanReassembler::StartsWithMagic(const io::CanFrame& frame) const {
  const auto& magic = ti_mmwave::kMagicWord;
  return frame.len >= magic.size() && std::equal(magic.begin(), magic.end(), frame.data.begin());
}

std::optional<TiCanPacket> TiCanReassembler::Push(const io::CanFrame& frame, Timestamp arrival) {
  ++stats_.frames;
  const Classified classified = Classify(frame);
  if (classified.role == Role::kForeign) {
    ++stats_.foreign_frames;
    return std::nullopt;
  }
  if (classified.role == Role::kOtherSensor) {
    ++stats_.other_sensor_frames;
    return std::nullopt;
  }
  if ((previous_starts_segment_ || pending_) && previous_ && frame == *previous_) {
    ++stats_.duplicate_frames;
    return std::nullopt;
  }
  const bool header_start = classified.role == Role::kHeader && StartsWithMagic(frame);
  previous_ = frame;
  previous_starts_segment_ =
      header_start || (classified.role == Role::kTlv && phase_ == Phase::kTlvHeader);

  if (pending_) {
    // A repeat inside the held-back packet's last payload would leave that payload's last frame
    // trailing, on the same identifier; a frame on any other identifier shows nothing trails.
    std::optional<TiCanPacket> released = std::exchange(pending_, std::nullopt);
    if (frame.id == segment_id_) {
      ++stats_.sequence_errors;
      return std::nullopt;
    }
    ++stats_.packets;
    const std::optional<TiCanPacket> completed =
        ContinueAfterPacket(frame, classified, arrival, header_start);
    // One frame never completes a packet: a header is followed by at least the padding to a
    // multiple of 32 bytes, and outside a packet nothing else is consumed.
    assert(!completed.has_value());
    (void)completed;
    return released;
  }
  return ContinueAfterPacket(frame, classified, arrival, header_start);
}

std::optional<TiCanPacket> TiCanReassembler::ContinueAfterPacket(const io::CanFrame& frame,
                                                                 const Classified& classified,
                                                                 Timestamp arrival,
                                                                 bool header_start) {
  if (header_start) {
    if (phase_ != Phase::kIdle) Abandon(stats_.interrupted_packets);
    StartPacket(arrival);
    return ConsumeHeaderFrame(frame);
  }
  if (phase_ == Phase::kIdle) {
    ++stats_.orphan_frames;
    return std::nullopt;
  }
  return ContinuePacket(frame, classified);
}

std::optional<TiCanPacket> TiCanReassembler::Finish() {
  if (phase_ != Phase::kIdle) Abandon(stats_.truncated_packets);
  previous_.reset();
  previous_starts_segment_ = false;
  if (pending_) ++stats_.packets;
  return std::exchange(pending_, std::nullopt);
}

void TiCanReassembler::StartPacket(Timestamp arrival) {
  phase_ = Phase::kHeader;
  packet_.clear();
  stamp_ = arrival;
  header_size_ = 0;
  total_len_ = 0;
  num_tlvs_ = 0;
  tlvs_done_ = 0;
}

void TiCanReassembler::Abandon(std::uint64_t& counter) {
  ++counter;
  phase_ = Phase::kIdle;
  packet_.clear();
}

std::optional<TiCanPacket> TiCanReassembler::ContinuePacket(const io::CanFrame& frame,
                                                            const Classified& classified) {
  switch (phase_) {
    case Phase::kHeader:
      if (classified.role != Role::kHeader) break;
      return ConsumeHeaderFrame(frame);
    case Phase::kTlvHeader:
      if (classified.role != Role::kTlv) break;
      return ConsumeTlvHeaderFrame(frame, classified);
    case Phase::kTlvPayload:
    case Phase::kPadding:
      if (frame.id != segment_id_) break;
      return ConsumeSegmentFrame(frame);
    case Phase::kIdle:
      assert(false && "ContinuePacket needs a packet in progress");
      break;
  }
  Abandon(stats_.sequence_errors);
  return std::nullopt;
}

std::optional<TiCanPacket> TiCanReassembler::ConsumeHeaderFrame(const io::CanFrame& frame) {
  const std::size_t before = packet_.size();
  packet_.insert(packet_.end(), frame.data.begin(), frame.data.begin() + frame.len);
  if (header_size_ == 0 && packet_.size() >= kSizeFieldsEnd) {
    header_size_ = ti_mmwave::HeaderSizeFor(LoadU32(packet_.data() + kVersionOffset),
                                            LoadU32(packet_.data() + kPlatformOffset));
  }
  // Until the size is known (classic frames), the first frames are full ones either way.
  const std::size_t target = header_size_ != 0 ? header_size_ : ti_mmwave::kHeaderProbeSize;
  if (frame.len != SegmentFrameLength(target - before, options_.mode)) {
    Abandon(stats_.sequence_errors);
    return std::nullopt;
  }
  packet_.resize(std::min(packet_.size(), target));
  if (packet_.size() < target) return std::nullopt;

  const Result<ti_mmwave::FrameHeader> header = ti_mmwave::DecodeFrameHeader(packet_);
  if (!header.ok()) {
    Abandon(stats_.bad_headers);
    return std::nullopt;
  }
  const std::uint64_t minimum_len =
      header_size_ + std::uint64_t{header->num_tlvs} * ti_mmwave::kTlvHeaderSize;
  if (header->total_packet_len < minimum_len ||
      header->total_packet_len > options_.max_packet_bytes) {
    Abandon(stats_.bad_headers);
    return std::nullopt;
  }
  total_len_ = header->total_packet_len;
  num_tlvs_ = header->num_tlvs;
  packet_.reserve(total_len_);
  return NextSegment();
}

std::optional<TiCanPacket> TiCanReassembler::ConsumeTlvHeaderFrame(const io::CanFrame& frame,
                                                                   const Classified& classified) {
  if (frame.len != SegmentFrameLength(ti_mmwave::kTlvHeaderSize, options_.mode)) {
    Abandon(stats_.sequence_errors);
    return std::nullopt;
  }
  const std::uint32_t type = LoadU32(frame.data.data());
  const std::uint32_t length = LoadU32(frame.data.data() + 4);
  // Room for this payload: what is left after this TLV header and the headers still to come.
  const std::size_t headers_to_come =
      std::size_t{num_tlvs_ - tlvs_done_} * ti_mmwave::kTlvHeaderSize;
  const std::size_t room = total_len_ - packet_.size() - headers_to_come;
  if (type != classified.tlv_type || length > room) {
    Abandon(stats_.inconsistent_tlvs);
    return std::nullopt;
  }
  packet_.insert(packet_.end(), frame.data.begin(), frame.data.begin() + ti_mmwave::kTlvHeaderSize);
  ++tlvs_done_;
  if (length == 0) return NextSegment();
  phase_ = Phase::kTlvPayload;
  segment_id_ = frame.id;
  segment_length_ = length;
  segment_remaining_ = length;
  return std::nullopt;
}

std::optional<TiCanPacket> TiCanReassembler::ConsumeSegmentFrame(const io::CanFrame& frame) {
  if (frame.len != SegmentFrameLength(segment_remaining_, options_.mode)) {
    Abandon(stats_.sequence_errors);
    return std::nullopt;
  }
  const std::size_t chunk = std::min<std::size_t>(segment_remaining_, frame.len);
  packet_.insert(packet_.end(), frame.data.begin(),
                 frame.data.begin() + static_cast<std::ptrdiff_t>(chunk));
  segment_remaining_ -= chunk;
  if (segment_remaining_ > 0) return std::nullopt;
  return NextSegment();
}

std::optional<TiCanPacket> TiCanReassembler::NextSegment() {
  if (tlvs_done_ < num_tlvs_) {
    phase_ = Phase::kTlvHeader;
    return std::nullopt;
  }
  assert(packet_.size() <= total_len_);
  const std::size_t padding = total_len_ - packet_.size();
  if (padding > 0) {
    phase_ = Phase::kPadding;
    segment_id_ = options_.PaddingId();
    segment_remaining_ = padding;
    return std::nullopt;
  }
  const std::size_t capacity = options_.FrameCapacity();
  const bool held_back = phase_ == Phase::kTlvPayload && segment_length_ >= 2 * capacity &&
                         segment_length_ % capacity == 0;
  phase_ = Phase::kIdle;
  TiCanPacket packet{stamp_, std::move(packet_)};
  packet_.clear();
  if (held_back) {
    pending_ = std::move(packet);
    return std::nullopt;
  }
  ++stats_.packets;
  return packet;
}

}  // namespace radcal::can
