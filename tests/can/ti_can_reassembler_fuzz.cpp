// libFuzzer target: arbitrary bytes -> a CAN frame sequence (ti_can_fuzz_input.hpp) -> the TI CAN
// reassembler and decoder. Besides not crashing, every packet it emits must be whole: exactly
// totalPacketLen bytes behind a decodable header, and it must survive encode -> reassemble
// unchanged (the reassembler only ever emits what the scheme can carry).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>

#include "radcal/can/ti_can_encoder.hpp"
#include "radcal/can/ti_can_reassembler.hpp"
#include "radcal/ti_mmwave/frame_packet.hpp"
#include "ti_can_fuzz_input.hpp"

namespace {

void Check(bool condition) {
  if (!condition) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace radcal;
  const can::fuzz::FuzzInput input = can::fuzz::ParseFuzzInput(std::span(data, size));
  can::TiCanReassembler reassembler(input.options);
  std::int64_t t_ns = 0;
  for (const io::CanFrame& frame : input.frames) {
    t_ns += 1000;
    const std::optional<can::TiCanPacket> packet = reassembler.Push(frame, Timestamp(t_ns));
    if (!packet) continue;
    const auto header = ti_mmwave::DecodeFrameHeader(packet->bytes);
    Check(header.ok());
    Check(header->total_packet_len == packet->bytes.size());
    Check(packet->stamp.ns() <= t_ns);
    (void)ti_mmwave::DecodeFramePacket(packet->bytes);

    const auto frames = can::EncodeTiCanFrames(packet->bytes, input.options);
    Check(frames.ok());
    can::TiCanReassembler again(input.options);
    std::optional<can::TiCanPacket> repeated;
    for (const io::CanFrame& encoded : *frames) {
      if (!repeated) repeated = again.Push(encoded, Timestamp(0));
    }
    if (!repeated) repeated = again.Finish();  // a packet held back for a trailing frame
    Check(repeated.has_value() && repeated->bytes == packet->bytes);
  }
  if (const std::optional<can::TiCanPacket> last = reassembler.Finish()) {
    Check(last->bytes.size() == ti_mmwave::DecodeFrameHeader(last->bytes)->total_packet_len);
  }
  Check(reassembler.stats().frames == input.frames.size());
  Check(!reassembler.InPacket());
  return 0;
}
