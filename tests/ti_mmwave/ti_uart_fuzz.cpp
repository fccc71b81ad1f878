// libFuzzer entry point for the TI UART decoders: the input is fed to both framings in pieces
// whose sizes its first byte chooses, and to the single-packet decoders whole. Besides memory
// errors it checks the decoder's byte accounting, which a framing bug would break.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>

#include "radcal/ti_mmwave/frame_packet.hpp"
#include "radcal/ti_mmwave/people_counting_packet.hpp"
#include "radcal/ti_mmwave/uart_frame_decoder.hpp"

namespace {

void FeedInPieces(std::span<const std::uint8_t> bytes, radcal::ti_mmwave::UartFraming framing,
                  std::uint32_t seed) {
  radcal::ti_mmwave::UartDecoderOptions options;
  options.framing = framing;
  options.max_packet_len = 64 * 1024;  // small enough that the fuzzer reaches the limit
  options.refine_stamps = true;
  std::uint64_t emitted = 0;
  radcal::ti_mmwave::UartFrameDecoder decoder(
      options, [&emitted](radcal::ti_mmwave::UartFrame&& frame) { emitted += frame.packet_len; });
  std::uint32_t state = seed | 1U;
  std::size_t offset = 0;
  std::int64_t t_ns = 0;
  while (offset < bytes.size()) {
    state = state * 1664525U + 1013904223U;
    const std::size_t size = std::min<std::size_t>(1 + (state >> 20) % 1500, bytes.size() - offset);
    decoder.Feed(bytes.subspan(offset, size), radcal::Timestamp(t_ns));
    t_ns += static_cast<std::int64_t>(state % 20'000'000);
    offset += size;
    if (decoder.buffered_bytes() > options.max_packet_len) std::abort();
  }
  decoder.Finish();
  const auto& stats = decoder.stats();
  if (stats.bytes_fed != bytes.size()) std::abort();
  if (emitted + stats.garbage_bytes + stats.dropped_bytes != stats.bytes_fed) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> bytes(data, size);
  const std::uint32_t seed = size > 0 ? data[0] : 0U;
  FeedInPieces(bytes, radcal::ti_mmwave::UartFraming::kOutOfBoxDemo, seed);
  FeedInPieces(bytes, radcal::ti_mmwave::UartFraming::kPeopleCounting, seed);
  (void)radcal::ti_mmwave::DecodeFramePacket(bytes);
  (void)radcal::ti_mmwave::DecodePeopleCountingPacket(bytes);
  return 0;
}
