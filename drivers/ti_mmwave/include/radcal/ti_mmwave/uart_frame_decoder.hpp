// UartFrameDecoder: TI mmWave frames out of an arbitrary cut UART byte stream.
//
// A serial port hands over bytes in pieces that have nothing to do with packets, and a port at
// 921600 baud that the host does not drain fast enough loses bytes. The decoder is fed chunks as
// they arrive and emits each complete, valid packet as a UartFrame through a callback, exactly
// once, the moment its last byte arrives. It never emits a partial packet. The framing is the
// out-of-box demo (frame_packet.hpp) or the 3-D People Counting lab (people_counting_packet.hpp).
//
// Framing state machine:
//   - search: bytes before a magic word are garbage (counted; each run of garbage is one resync).
//   - header: once the header is in, its length is checked (at least a header, at most
//     max_packet_len, for the out-of-box demo a multiple of 32; for People Counting the header
//     checksum). A bad header is garbage: the decoder skips its magic word and searches again, so
//     a corrupted huge length never makes it wait for, or buffer, that many bytes.
//   - body: while the announced length fills, a new magic word inside it means that the UART lost
//     bytes of this packet: it is counted as truncated, dropped, and the new packet starts there.
//   - complete: the packet is decoded strictly; an inconsistent one (TLVs that do not fill the
//     length, point counts that disagree) is counted as malformed and dropped.
// Memory is bounded by max_packet_len plus one fed chunk.
//
// Timestamps: a frame's `arrival` is the host arrival of its first byte. Feed() receives the
// arrival of the chunk's first byte; a packet starting k bytes into the stream after it arrived k
// byte times later at the configured line rate (baud, 10 bits per byte for 8N1). That is exact for
// a port that delivers bytes as they come and an upper bound on the error (one chunk's transfer
// time) for one that batches. frame.stamp is `arrival`, or, with refine_stamps, the CpuCycleClock
// estimate from timeCpuCycles (SDK framing only: People Counting headers have no counter).
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <optional>
#include <set>
#include <span>
#include <string>
#include <vector>

#include "radcal/core/radar_frame.hpp"
#include "radcal/core/time.hpp"
#include "radcal/ti_mmwave/cpu_cycle_clock.hpp"
#include "radcal/ti_mmwave/people_counting_packet.hpp"

namespace radcal::ti_mmwave {

enum class UartFraming {
  kOutOfBoxDemo,    // SDK 1.x/2.x/3.x out-of-box demo and the labs that reuse its framing
  kPeopleCounting,  // 3-D People Counting lab: 48-byte header with checksum
};

struct UartDecoderOptions {
  UartFraming framing = UartFraming::kOutOfBoxDemo;
  /// Longest packet accepted; a header announcing more is treated as garbage. 256 KiB holds the
  /// largest heat-map TLVs of the demo configurations.
  std::size_t max_packet_len = 256 * 1024;
  /// Line rate, to place packets that start inside a chunk.
  std::uint32_t baud_rate = 921600;
  std::uint32_t bits_per_byte = 10;  // 8N1: start + 8 data + stop
  /// Stamp frames with CpuCycleClock instead of the raw host arrival (out-of-box framing only).
  bool refine_stamps = false;
  CpuCycleClockOptions clock;

  bool IsValid(std::string* error) const;
};

/// One decoded frame with what the packet said about itself.
struct UartFrame {
  RadarFrame frame;            // stamp: arrival or its refinement (see above)
  Timestamp arrival;           // host arrival of the first byte
  std::size_t packet_len = 0;  // bytes of the packet in the stream
  std::uint32_t version = 0;
  std::uint32_t platform = 0;
  std::uint32_t time_cpu_cycles = 0;  // 0 for People Counting
  std::uint32_t sub_frame_number = 0;
  std::vector<std::uint32_t> tlv_types;  // in packet order
  bool has_side_info = false;          // snr_db/noise_db are real (SDK 3.x TLV 7, People Counting)
  std::vector<TrackedTarget> targets;  // People Counting TLV 7
  std::vector<std::uint8_t> target_index;  // People Counting TLV 8 (previous frame's points)
};

/// A packet that started but was not emitted.
struct DroppedPacket {
  enum class Reason { kTruncated, kMalformed, kBadHeader, kEndOfStream };
  Reason reason;
  std::optional<std::uint32_t> frame_number;  // when the header could be read
  std::size_t announced_len = 0;              // 0 when the header could not be read
  std::size_t received_len = 0;               // bytes from its magic word to where it was cut
  Timestamp arrival;
  std::string message;  // why, for logs
};

struct UartDecoderStats {
  std::uint64_t bytes_fed = 0;
  std::uint64_t frames = 0;              // emitted
  std::uint64_t garbage_bytes = 0;       // outside any packet, skipped while searching
  std::uint64_t resyncs = 0;             // runs of garbage bytes
  std::uint64_t truncated_frames = 0;    // new magic word inside the announced length
  std::uint64_t malformed_frames = 0;    // complete length, inconsistent content
  std::uint64_t bad_headers = 0;         // impossible length (People Counting: checksum errors too)
  std::uint64_t checksum_errors = 0;     // People Counting header checksum mismatches
  std::uint64_t truncated_tail = 0;      // packet still incomplete at Finish()
  std::uint64_t dropped_bytes = 0;       // bytes of packets that were not emitted
  std::uint64_t zero_object_frames = 0;  // emitted frames without points that carry a point TLV
  std::uint64_t frame_number_gaps = 0;  // emitted frame numbers that do not follow the previous one
  std::uint64_t missing_frames = 0;     // sum of the forward gaps (frame numbers never emitted)
  std::uint64_t skipped_tlvs = 0;       // TLVs not decoded, skipped by their length
  std::set<std::uint32_t> tlv_types_seen;     // in emitted frames, decoded or skipped
  std::set<std::uint32_t> skipped_tlv_types;  // the subset that was skipped
};

class UartFrameDecoder {
 public:
  using FrameCallback = std::function<void(UartFrame&&)>;
  using DropCallback = std::function<void(const DroppedPacket&)>;

  /// options must be valid (asserted: validate user options with IsValid first). on_drop may be
  /// empty.
  UartFrameDecoder(const UartDecoderOptions& options, FrameCallback on_frame,
                   DropCallback on_drop = {});

  /// Feeds the next bytes of the stream; `arrival` is when the first of them arrived on the host.
  /// Calls on_frame for every packet completed by these bytes.
  void Feed(std::span<const std::uint8_t> bytes, Timestamp arrival);

  /// End of stream: a packet still incomplete is counted (truncated_tail) and dropped, left-over
  /// bytes are garbage. The decoder can be fed again afterwards, as a new stream.
  void Finish();

  const UartDecoderStats& stats() const { return stats_; }
  const UartDecoderOptions& options() const { return options_; }
  /// Bytes held for an incomplete packet or a possible magic word (at most max_packet_len + 7
  /// between calls).
  std::size_t buffered_bytes() const { return buffer_.size() - head_; }

 private:
  struct ChunkMark {
    std::uint64_t stream_offset;
    Timestamp arrival;
  };

  void Process();
  bool StartPacket();  // at a magic word: read and check the header; false if more bytes needed
  void CompletePacket();
  void Drop(DroppedPacket::Reason reason, std::size_t length, std::string message);
  void Emit(UartFrame&& frame);
  void Consume(std::size_t count);
  void SkipGarbage(std::size_t count);
  Timestamp ArrivalAt(std::uint64_t stream_offset);
  std::int64_t LineTimeNs(std::uint64_t bytes) const;
  std::size_t HeaderProbeSize() const;

  UartDecoderOptions options_;
  FrameCallback on_frame_;
  DropCallback on_drop_;
  std::optional<CpuCycleClock> clock_;
  UartDecoderStats stats_;

  std::vector<std::uint8_t> buffer_;  // unconsumed bytes start at head_
  std::size_t head_ = 0;
  std::uint64_t head_stream_offset_ = 0;  // stream offset of buffer_[head_]
  std::deque<ChunkMark> marks_;           // arrivals of the chunks that still hold buffered bytes

  bool in_garbage_ = false;
  bool in_packet_ = false;  // buffer_[head_] starts a packet with a checked header
  std::size_t packet_len_ = 0;
  std::optional<std::uint32_t> packet_frame_number_;
  std::size_t scanned_to_ = 0;  // magic-word scan inside the packet has covered [8, scanned_to_)
  Timestamp packet_arrival_;
  std::optional<std::uint32_t> last_frame_number_;
};

}  // namespace radcal::ti_mmwave
