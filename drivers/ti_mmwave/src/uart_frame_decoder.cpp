#include "radcal/ti_mmwave/uart_frame_decoder.hpp"

#include <algorithm>
#include <cassert>
#include <cstring>
#include <utility>

#include "radcal/ti_mmwave/frame_packet.hpp"

namespace radcal::ti_mmwave {
namespace {

constexpr std::size_t kNotFound = static_cast<std::size_t>(-1);
constexpr std::size_t kMagicSize = kMagicWord.size();

/// First q in [from, to - 8] where the whole magic word lies in data[q, q + 8), or kNotFound.
std::size_t FindMagic(const std::uint8_t* data, std::size_t from, std::size_t to) {
  if (to < kMagicSize) return kNotFound;
  const std::size_t last = to - kMagicSize;
  std::size_t q = from;
  while (q <= last) {
    const void* hit = std::memchr(data + q, kMagicWord[0], last - q + 1);
    if (hit == nullptr) return kNotFound;
    q = static_cast<std::size_t>(static_cast<const std::uint8_t*>(hit) - data);
    if (std::memcmp(data + q, kMagicWord.data(), kMagicSize) == 0) return q;
    ++q;
  }
  return kNotFound;
}

/// Length of the longest proper prefix of the magic word that ends data[0, size).
std::size_t MagicPrefixAtEnd(const std::uint8_t* data, std::size_t size) {
  for (std::size_t k = std::min(size, kMagicSize - 1); k > 0; --k) {
    if (std::memcmp(data + size - k, kMagicWord.data(), k) == 0) return k;
  }
  return 0;
}

}  // namespace

bool UartDecoderOptions::IsValid(std::string* error) const {
  const std::size_t min_len =
      framing == UartFraming::kPeopleCounting ? kPeopleCountingHeaderSize : kHeaderSizeSdk3;
  if (max_packet_len < min_len || max_packet_len > (std::size_t{1} << 31)) {
    *error = "UartDecoderOptions: max_packet_len must be in [" + std::to_string(min_len) +
             ", 2^31], got " + std::to_string(max_packet_len);
    return false;
  }
  if (baud_rate == 0 || baud_rate > 100'000'000 || bits_per_byte < 8 || bits_per_byte > 12) {
    *error = "UartDecoderOptions: baud_rate must be in (0, 1e8] and bits_per_byte in [8, 12]";
    return false;
  }
  if (refine_stamps && !clock.IsValid(error)) return false;
  return true;
}

UartFrameDecoder::UartFrameDecoder(const UartDecoderOptions& options, FrameCallback on_frame,
                                   DropCallback on_drop)
    : options_(options), on_frame_(std::move(on_frame)), on_drop_(std::move(on_drop)) {
  [[maybe_unused]] std::string error;
  assert(options_.IsValid(&error));
  assert(on_frame_);
  if (options_.refine_stamps && options_.framing == UartFraming::kOutOfBoxDemo) {
    clock_.emplace(options_.clock);
  }
}

void UartFrameDecoder::Feed(std::span<const std::uint8_t> bytes, Timestamp arrival) {
  if (bytes.empty()) return;
  stats_.bytes_fed += bytes.size();
  marks_.push_back(ChunkMark{head_stream_offset_ + (buffer_.size() - head_), arrival});
  // Slices of at most max_packet_len keep the buffer bounded whatever the chunk size.
  while (!bytes.empty()) {
    const std::size_t slice = std::min(bytes.size(), options_.max_packet_len);
    buffer_.insert(buffer_.end(), bytes.begin(),
                   bytes.begin() + static_cast<std::ptrdiff_t>(slice));
    bytes = bytes.subspan(slice);
    Process();
    if (head_ > 0) {
      buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(head_));
      head_ = 0;
    }
  }
  while (marks_.size() >= 2 && marks_[1].stream_offset <= head_stream_offset_) marks_.pop_front();
}

void UartFrameDecoder::Finish() {
  if (in_packet_) {
    ++stats_.truncated_tail;
    const std::size_t received = buffer_.size() - head_;
    Drop(DroppedPacket::Reason::kEndOfStream, received,
         "stream ended after " + std::to_string(received) + " of " + std::to_string(packet_len_) +
             " bytes");
  }
  SkipGarbage(buffer_.size() - head_);
  buffer_.clear();
  head_ = 0;
  in_garbage_ = false;
  while (marks_.size() >= 2) marks_.pop_front();
}

void UartFrameDecoder::Process() {
  for (;;) {
    const std::size_t available = buffer_.size() - head_;
    const std::uint8_t* data = buffer_.data() + head_;
    if (!in_packet_) {
      const std::size_t magic = FindMagic(data, 0, available);
      if (magic == kNotFound) {
        // A magic word may be arriving: keep its first bytes.
        SkipGarbage(available - MagicPrefixAtEnd(data, available));
        return;
      }
      SkipGarbage(magic);
      if (!StartPacket()) return;
      continue;
    }
    const std::size_t limit = std::min(packet_len_, available);
    const std::size_t next_magic = FindMagic(data, scanned_to_, limit);
    if (next_magic != kNotFound) {
      ++stats_.truncated_frames;
      Drop(DroppedPacket::Reason::kTruncated, next_magic,
           "next magic word after " + std::to_string(next_magic) + " of " +
               std::to_string(packet_len_) + " announced bytes");
      continue;
    }
    if (limit >= kMagicSize) scanned_to_ = std::max(scanned_to_, limit - (kMagicSize - 1));
    if (available < packet_len_) return;
    CompletePacket();
  }
}

std::size_t UartFrameDecoder::HeaderProbeSize() const {
  return options_.framing == UartFraming::kPeopleCounting ? kPeopleCountingHeaderSize
                                                          : kHeaderProbeSize;
}

bool UartFrameDecoder::StartPacket() {
  const std::size_t available = buffer_.size() - head_;
  if (available < HeaderProbeSize()) return false;
  const std::span<const std::uint8_t> bytes(buffer_.data() + head_, available);
  std::uint32_t frame_number = 0;
  std::size_t length = 0;
  std::string problem;
  if (options_.framing == UartFraming::kPeopleCounting) {
    if (!PeopleCountingChecksumOk(bytes)) ++stats_.checksum_errors;
    Result<PeopleCountingHeader> header = DecodePeopleCountingHeader(bytes);
    if (header) {
      frame_number = header->frame_number;
      length = header->total_packet_len;
    } else {
      problem = header.error().message;
    }
  } else {
    Result<FrameHeader> header = DecodeFrameHeader(bytes);
    if (header) {
      frame_number = header->frame_number;
      length = header->total_packet_len;
    } else {
      problem = header.error().message;
    }
  }
  if (problem.empty() && length > options_.max_packet_len) {
    problem = "announced length " + std::to_string(length) + " exceeds max_packet_len " +
              std::to_string(options_.max_packet_len);
  }
  if (!problem.empty()) {
    // Only the magic word is known to belong to this packet; what follows is searched again.
    ++stats_.bad_headers;
    packet_frame_number_.reset();
    packet_len_ = 0;
    packet_arrival_ = ArrivalAt(head_stream_offset_);
    Drop(DroppedPacket::Reason::kBadHeader, kMagicSize, std::move(problem));
    return true;
  }
  in_packet_ = true;
  in_garbage_ = false;
  packet_len_ = length;
  packet_frame_number_ = frame_number;
  scanned_to_ = kMagicSize;
  packet_arrival_ = ArrivalAt(head_stream_offset_);
  return true;
}

void UartFrameDecoder::CompletePacket() {
  const std::span<const std::uint8_t> packet(buffer_.data() + head_, packet_len_);
  UartFrame out;
  out.arrival = packet_arrival_;
  out.packet_len = packet_len_;
  std::size_t decoded_tlvs = 0;
  bool has_point_tlv = false;
  if (options_.framing == UartFraming::kPeopleCounting) {
    Result<DecodedPeopleCountingPacket> decoded = DecodePeopleCountingPacket(packet);
    if (!decoded) {
      ++stats_.malformed_frames;
      Drop(DroppedPacket::Reason::kMalformed, packet_len_, decoded.error().message);
      return;
    }
    out.frame = std::move(decoded->frame);
    out.version = decoded->header.version;
    out.platform = decoded->header.platform;
    out.sub_frame_number = decoded->header.sub_frame_number;
    out.tlv_types = std::move(decoded->tlv_types);
    out.targets = std::move(decoded->targets);
    out.target_index = std::move(decoded->target_index);
    for (const std::uint32_t type : out.tlv_types) {
      if (type == people_counting_tlv_type::kCompressedPoints) {
        has_point_tlv = true;
        out.has_side_info = true;
      }
      if (type == people_counting_tlv_type::kCompressedPoints ||
          type == people_counting_tlv_type::kTargets ||
          type == people_counting_tlv_type::kTargetIndex) {
        ++decoded_tlvs;
        stats_.tlv_types_seen.insert(type);
      } else {
        ++stats_.skipped_tlvs;
        stats_.tlv_types_seen.insert(type);
        stats_.skipped_tlv_types.insert(type);
      }
    }
  } else {
    Result<DecodedPacket> decoded = DecodeFramePacket(packet);
    if (!decoded) {
      ++stats_.malformed_frames;
      Drop(DroppedPacket::Reason::kMalformed, packet_len_, decoded.error().message);
      return;
    }
    out.frame = std::move(decoded->frame);
    out.version = decoded->header.version;
    out.platform = decoded->header.platform;
    out.time_cpu_cycles = decoded->header.time_cpu_cycles;
    out.sub_frame_number = decoded->header.sub_frame_number;
    out.tlv_types = std::move(decoded->tlv_types);
    out.has_side_info = decoded->has_side_info;
    const bool q_format = UsesQFormatPoints(out.version);
    for (const std::uint32_t type : out.tlv_types) {
      stats_.tlv_types_seen.insert(type);
      if (type == tlv_type::kDetectedPoints) has_point_tlv = true;
      const bool decoded_type = type == tlv_type::kDetectedPoints ||
                                (!q_format && type == tlv_type::kDetectedPointsSideInfo);
      if (decoded_type) {
        ++decoded_tlvs;
      } else {
        ++stats_.skipped_tlvs;
        stats_.skipped_tlv_types.insert(type);
      }
    }
  }
  if (has_point_tlv && out.frame.points.empty()) ++stats_.zero_object_frames;
  in_packet_ = false;
  Consume(packet_len_);
  Emit(std::move(out));
}

void UartFrameDecoder::Emit(UartFrame&& frame) {
  const std::uint32_t number = frame.frame.frame_number;
  if (last_frame_number_ && number != *last_frame_number_ + 1) {
    ++stats_.frame_number_gaps;
    const std::uint32_t step = number - *last_frame_number_;  // wraps like the counter
    if (step != 0 && step < (1U << 31)) stats_.missing_frames += step - 1;
  }
  last_frame_number_ = number;
  frame.frame.stamp = clock_ ? clock_->Refine(frame.time_cpu_cycles, frame.arrival) : frame.arrival;
  ++stats_.frames;
  on_frame_(std::move(frame));
}

void UartFrameDecoder::Drop(DroppedPacket::Reason reason, std::size_t length, std::string message) {
  stats_.dropped_bytes += length;
  if (on_drop_) {
    DroppedPacket dropped{reason, packet_frame_number_, packet_len_,
                          length, packet_arrival_,      std::move(message)};
    on_drop_(dropped);
  }
  in_packet_ = false;
  packet_frame_number_.reset();
  Consume(length);
}

void UartFrameDecoder::Consume(std::size_t count) {
  assert(count <= buffer_.size() - head_);
  head_ += count;
  head_stream_offset_ += count;
}

void UartFrameDecoder::SkipGarbage(std::size_t count) {
  if (count == 0) return;
  stats_.garbage_bytes += count;
  if (!in_garbage_) {
    ++stats_.resyncs;
    in_garbage_ = true;
  }
  Consume(count);
}

std::int64_t UartFrameDecoder::LineTimeNs(std::uint64_t bytes) const {
  // Split so that no product overflows: whole seconds of line time, then the rest.
  const std::uint64_t baud = options_.baud_rate;
  const std::uint64_t bits = bytes * options_.bits_per_byte;
  const std::uint64_t seconds = bits / baud;
  const std::uint64_t rest_bits = bits % baud;
  return static_cast<std::int64_t>(seconds * 1'000'000'000ULL +
                                   rest_bits * 1'000'000'000ULL / baud);
}

Timestamp UartFrameDecoder::ArrivalAt(std::uint64_t stream_offset) {
  while (marks_.size() >= 2 && marks_[1].stream_offset <= stream_offset) marks_.pop_front();
  assert(!marks_.empty() && marks_.front().stream_offset <= stream_offset);
  const ChunkMark& mark = marks_.front();
  return mark.arrival + Duration(LineTimeNs(stream_offset) - LineTimeNs(mark.stream_offset));
}

}  // namespace radcal::ti_mmwave
