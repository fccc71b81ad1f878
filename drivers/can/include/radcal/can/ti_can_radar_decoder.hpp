// TiCanRadarDecoder: CAN frames of the TI scheme in, decoded radar frames out.
//
// The reassembler (ti_can_reassembler.hpp) turns frames into whole packets; this class hands each
// packet to ti_mmwave::DecodeFramePacket, the same decoder the UART path uses, and stamps the
// RadarFrame with the arrival time of the packet's header frame. A packet that reassembles but
// does not decode is counted and dropped, never emitted in part. Frame-number gaps between
// consecutive decoded packets are counted too: with no sequence counter on the bus they are the
// only trace of packets lost whole.
#pragma once

#include <cstdint>
#include <optional>

#include "radcal/can/ti_can_options.hpp"
#include "radcal/can/ti_can_reassembler.hpp"
#include "radcal/core/result.hpp"
#include "radcal/core/time.hpp"
#include "radcal/io/can_frame.hpp"
#include "radcal/ti_mmwave/frame_packet.hpp"

namespace radcal::can {

struct TiCanRadarDecoderStats {
  TiCanReassemblerStats reassembly;
  std::uint64_t decoded_packets = 0;  // packets that decoded into a RadarFrame
  std::uint64_t decode_errors = 0;    // complete packets that DecodeFramePacket rejected
  /// Frame numbers skipped between consecutive decoded packets (wrap-around aware; a frame
  /// number that goes backwards, e.g. a sensor restart, counts nothing).
  std::uint64_t frame_number_gaps = 0;
};

class TiCanRadarDecoder {
 public:
  /// `options` must be valid (asserted).
  explicit TiCanRadarDecoder(const TiCanOptions& options);

  /// Feeds the next frame; returns the decoded packet (frame.stamp = header arrival) when this
  /// frame completes one that decodes.
  std::optional<ti_mmwave::DecodedPacket> Push(const io::CanFrame& frame, Timestamp arrival);

  /// End of stream (see TiCanReassembler::Finish): returns a held-back packet, decoded.
  std::optional<ti_mmwave::DecodedPacket> Finish();

  TiCanRadarDecoderStats stats() const;
  /// Why the most recent rejected packet failed to decode, for diagnostics.
  const std::optional<Error>& last_decode_error() const { return last_decode_error_; }

 private:
  std::optional<ti_mmwave::DecodedPacket> Decode(std::optional<TiCanPacket> packet);

  TiCanReassembler reassembler_;
  std::uint64_t decoded_packets_ = 0;
  std::uint64_t decode_errors_ = 0;
  std::uint64_t frame_number_gaps_ = 0;
  std::optional<std::uint32_t> last_frame_number_;
  std::optional<Error> last_decode_error_;
};

}  // namespace radcal::can
