// TiCanReassembler: TI CAN scheme frames back into whole frame packets.
//
// The scheme (ti_can_options.hpp) has no sequence counter, so the reassembler follows the packet
// as it announces itself: the header frame (recognised by the magic word at its start) gives
// totalPacketLen and numTLVs, each TLV header gives its type and length, and from these it knows
// exactly which identifier and which frame length must come next. Any frame of this sensor that
// does not fit that expectation means a frame was lost or repeated; the packet is abandoned (never
// emitted in part) and the frames that follow are ignored until the next header frame, where
// reassembly starts afresh. A header frame in the middle of a packet abandons the packet and
// starts the new one, so a lost tail costs only its own packet.
//
// What is ignored without disturbing a packet in progress, because a shared bus carries it:
// frames that are not in the scheme (other identifiers, 11-bit identifiers, remote requests,
// error frames) and the scheme's frames of another sensor offset. An immediate byte-for-byte
// repeat of a single-frame segment start (the header's first frame, a TLV header) cannot be new
// data and is dropped as a duplicate; any other repeat is caught by the length bookkeeping.
//
// A TLV header whose type does not match its identifier, or whose length would overrun
// totalPacketLen, abandons the packet: the announced lengths are all the reassembler can trust.
// A packet that completes is checked no further; ti_mmwave::DecodeFramePacket validates contents.
//
// One case needs patience: when the packet ends (no padding) with a TLV payload of two or more
// frames of equal length, a repeated frame inside that payload would shift its content and still
// fill the announced length; only a frame trailing the packet reveals it. Such a packet is held
// back until the next frame of this sensor decides: a new header releases it (normally one radar
// frame period later; any frame on another identifier does), a byte-for-byte repeat of the last
// frame changes nothing and is dropped as a duplicate, and any other frame on the payload's own
// identifier is the trailing frame of a shift and abandons the packet as a sequence error.
// Finish() releases it too.
//
// Limit of the scheme: a lost frame and a duplicated frame of equal length inside the same
// segment cancel out in the bookkeeping; without a sequence counter or checksum the swapped
// content cannot be detected (any single loss or repeat in a packet is).
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "radcal/can/ti_can_options.hpp"
#include "radcal/core/time.hpp"
#include "radcal/io/can_frame.hpp"

namespace radcal::can {

/// One reassembled packet: exactly totalPacketLen bytes, starting with the magic word.
struct TiCanPacket {
  /// Arrival time of the header's first frame: the closest the bus gets to the frame's start.
  Timestamp stamp;
  std::vector<std::uint8_t> bytes;
};

/// Counters; every frame pushed lands in `frames`, and each abandoned packet in exactly one of
/// the packet error counters.
struct TiCanReassemblerStats {
  std::uint64_t frames = 0;   // every frame pushed
  std::uint64_t packets = 0;  // complete packets emitted
  // Ignored frames (a packet in progress continues):
  std::uint64_t foreign_frames = 0;       // not the scheme: other ids, 11-bit, RTR, error frames
  std::uint64_t other_sensor_frames = 0;  // the scheme's ids with another sensor offset
  std::uint64_t duplicate_frames = 0;     // immediate repeat of a header or TLV header frame,
                                          // or of a held-back packet's last frame
  std::uint64_t orphan_frames = 0;        // this sensor's frames outside any packet
  // Abandoned packets (nothing emitted):
  std::uint64_t bad_headers = 0;          // header undecodable, lengths impossible or too large
  std::uint64_t sequence_errors = 0;      // wrong id or length for its place, or trailing a
                                          // held-back packet
  std::uint64_t inconsistent_tlvs = 0;    // TLV type differs from its id, or length overruns
  std::uint64_t interrupted_packets = 0;  // a new header arrived before the packet was complete
  std::uint64_t truncated_packets = 0;    // the stream ended inside a packet (Finish)

  std::uint64_t AbandonedPackets() const {
    return bad_headers + sequence_errors + inconsistent_tlvs + interrupted_packets +
           truncated_packets;
  }
  friend bool operator==(const TiCanReassemblerStats&, const TiCanReassemblerStats&) = default;
};

class TiCanReassembler {
 public:
  /// `options` must be valid (asserted).
  explicit TiCanReassembler(const TiCanOptions& options);

  /// Feeds the next frame in arrival order; returns a packet when this frame completes one (or
  /// releases a held-back one, see above).
  std::optional<TiCanPacket> Push(const io::CanFrame& frame, Timestamp arrival);

  /// The stream has ended: a packet in progress is counted as truncated and dropped; a held-back
  /// packet is released.
  std::optional<TiCanPacket> Finish();

  /// True while a packet is partly received or held back.
  bool InPacket() const { return phase_ != Phase::kIdle || pending_.has_value(); }

  const TiCanReassemblerStats& stats() const { return stats_; }
  const TiCanOptions& options() const { return options_; }

 private:
  enum class Phase { kIdle, kHeader, kTlvHeader, kTlvPayload, kPadding };
  enum class Role { kForeign, kOtherSensor, kHeader, kTlv, kPadding };
  struct Classified {
    Role role = Role::kForeign;
    std::uint32_t tlv_type = 0;  // for kTlv
  };

  Classified Classify(const io::CanFrame& frame) const;
  bool StartsWithMagic(const io::CanFrame& frame) const;
  void StartPacket(Timestamp arrival);
  /// Push after the duplicate and held-back checks.
  std::optional<TiCanPacket> ContinueAfterPacket(const io::CanFrame& frame,
                                                 const Classified& classified, Timestamp arrival,
                                                 bool header_start);
  std::optional<TiCanPacket> ContinuePacket(const io::CanFrame& frame, const Classified& role);
  std::optional<TiCanPacket> ConsumeHeaderFrame(const io::CanFrame& frame);
  std::optional<TiCanPacket> ConsumeTlvHeaderFrame(const io::CanFrame& frame,
                                                   const Classified& role);
  std::optional<TiCanPacket> ConsumeSegmentFrame(const io::CanFrame& frame);
  /// After a segment ends: the next TLV header, the padding, or the finished packet.
  std::optional<TiCanPacket> NextSegment();
  void Abandon(std::uint64_t& counter);

  TiCanOptions options_;
  TiCanReassemblerStats stats_;

  Phase phase_ = Phase::kIdle;
  std::vector<std::uint8_t> packet_;
  Timestamp stamp_;
  std::size_t header_size_ = 0;  // 0 until the header's first fields are in
  std::size_t total_len_ = 0;
  std::uint32_t num_tlvs_ = 0;
  std::uint32_t tlvs_done_ = 0;
  std::uint32_t segment_id_ = 0;
  std::size_t segment_length_ = 0;
  std::size_t segment_remaining_ = 0;
  std::optional<TiCanPacket> pending_;  // complete, held back until the next frame decides

  // The last frame of this sensor, for duplicate detection, and whether it started a
  // single-frame segment (a header's first frame or a TLV header).
  std::optional<io::CanFrame> previous_;
  bool previous_starts_segment_ = false;
};

}  // namespace radcal::can
