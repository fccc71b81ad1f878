#include "radcal/can/ti_can_radar_decoder.hpp"

#include <utility>

namespace radcal::can {

TiCanRadarDecoder::TiCanRadarDecoder(const TiCanOptions& options) : reassembler_(options) {}

std::optional<ti_mmwave::DecodedPacket> TiCanRadarDecoder::Push(const io::CanFrame& frame,
                                                                Timestamp arrival) {
  return Decode(reassembler_.Push(frame, arrival));
}

std::optional<ti_mmwave::DecodedPacket> TiCanRadarDecoder::Finish() {
  return Decode(reassembler_.Finish());
}

std::optional<ti_mmwave::DecodedPacket> TiCanRadarDecoder::Decode(
    std::optional<TiCanPacket> packet) {
  if (!packet) return std::nullopt;
  Result<ti_mmwave::DecodedPacket> decoded = ti_mmwave::DecodeFramePacket(packet->bytes);
  if (!decoded.ok()) {
    ++decode_errors_;
    last_decode_error_ = decoded.error();
    return std::nullopt;
  }
  ++decoded_packets_;
  const std::uint32_t frame_number = decoded->frame.frame_number;
  if (last_frame_number_) {
    // Unsigned difference: wraps correctly at 2^32; a step back shows up as a huge value.
    const std::uint32_t step = frame_number - *last_frame_number_;
    if (step > 1 && step < 0x80000000U) frame_number_gaps_ += step - 1;
  }
  last_frame_number_ = frame_number;
  decoded->frame.stamp = packet->stamp;
  return std::move(decoded).value();
}

TiCanRadarDecoderStats TiCanRadarDecoder::stats() const {
  return {reassembler_.stats(), decoded_packets_, decode_errors_, frame_number_gaps_};
}

}  // namespace radcal::can
