// Decoding throughput of the TI UART stream decoder: a realistic SDK 3.x stream (frames of 64
// points with side info, as the out-of-box demo sends them) and the real xwr68xx capture (heavier
// in skipped TLVs), fed in 4 KiB reads like a serial driver's.
#include <benchmark/benchmark.h>

#include <cstdint>
#include <filesystem>
#include <random>
#include <vector>

#include "radcal/io/byte_capture.hpp"
#include "radcal/ti_mmwave/frame_packet.hpp"
#include "radcal/ti_mmwave/uart_frame_decoder.hpp"

namespace {

using radcal::ti_mmwave::UartDecoderOptions;
using radcal::ti_mmwave::UartFrame;
using radcal::ti_mmwave::UartFrameDecoder;

std::vector<std::uint8_t> SimulatedStream(std::size_t frames, std::size_t points_per_frame) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> position(-20.0F, 20.0F);
  std::uniform_real_distribution<float> doppler(-3.0F, 3.0F);
  std::vector<std::uint8_t> stream;
  for (std::size_t n = 0; n < frames; ++n) {
    radcal::RadarFrame frame;
    frame.frame_number = static_cast<std::uint32_t>(n);
    for (std::size_t i = 0; i < points_per_frame; ++i) {
      frame.points.push_back(radcal::RadarPoint{position(rng), position(rng), position(rng),
                                                doppler(rng), 12.3F, -5.6F});
    }
    const std::vector<std::uint8_t> packet = radcal::ti_mmwave::EncodeFramePacket(frame);
    stream.insert(stream.end(), packet.begin(), packet.end());
  }
  return stream;
}

void DecodeInReads(benchmark::State& state, const std::vector<std::uint8_t>& stream) {
  constexpr std::size_t kRead = 4096;
  std::size_t points = 0;
  std::size_t frames = 0;
  for (auto _ : state) {
    points = 0;
    frames = 0;
    UartFrameDecoder decoder(UartDecoderOptions{}, [&points, &frames](UartFrame&& frame) {
      points += frame.frame.points.size();
      ++frames;
    });
    for (std::size_t offset = 0; offset < stream.size(); offset += kRead) {
      const std::size_t size = std::min(kRead, stream.size() - offset);
      decoder.Feed(std::span<const std::uint8_t>(stream).subspan(offset, size),
                   radcal::Timestamp(static_cast<std::int64_t>(offset)));
    }
    decoder.Finish();
    benchmark::DoNotOptimize(points);
  }
  // Per pass over the stream, so that a decoder that drops frames shows here.
  state.counters["frames"] = static_cast<double>(frames);
  state.counters["points"] = static_cast<double>(points);
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * stream.size()));
}

void BM_DecodeSimulated64Points(benchmark::State& state) {
  static const std::vector<std::uint8_t> stream = SimulatedStream(2000, 64);
  DecodeInReads(state, stream);
}
BENCHMARK(BM_DecodeSimulated64Points)->Unit(benchmark::kMillisecond);

void BM_DecodeXwr68xxCapture(benchmark::State& state) {
  static const std::vector<std::uint8_t> stream = [] {
    const auto path =
        std::filesystem::path(RADCAL_SHARED_DATA_DIR) / "ti-uart" / "xwr68xx_sdk3.3_oob_stream.dat";
    radcal::Result<std::vector<std::uint8_t>> capture = radcal::io::ReadByteCapture(path);
    std::vector<std::uint8_t> repeated;
    if (!capture) return repeated;
    for (int i = 0; i < 20; ++i) repeated.insert(repeated.end(), capture->begin(), capture->end());
    return repeated;
  }();
  if (stream.empty()) {
    state.SkipWithError("xwr68xx capture not found");
    return;
  }
  DecodeInReads(state, stream);
}
BENCHMARK(BM_DecodeXwr68xxCapture)->Unit(benchmark::kMillisecond);

}  // namespace
