// TI CAN scheme throughput: reassembling and decoding CAN-FD frame streams of 64-point frames,
// and encoding packets into frames. Bytes are packet bytes (what the UART would carry).
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "radcal/can/ti_can_encoder.hpp"
#include "radcal/can/ti_can_radar_decoder.hpp"
#include "radcal/can/ti_can_reassembler.hpp"
#include "radcal/ti_mmwave/frame_packet.hpp"

namespace {

using namespace radcal;

RadarFrame Frame64(std::uint32_t number, std::mt19937_64& rng) {
  std::uniform_real_distribution<float> value(-30.0F, 30.0F);
  RadarFrame frame;
  frame.frame_number = number;
  for (int i = 0; i < 64; ++i) {
    frame.points.push_back({value(rng), value(rng), value(rng), value(rng), 12.3F, 4.5F});
  }
  return frame;
}

struct Stream {
  std::vector<io::CanFrame> frames;
  std::size_t packet_bytes = 0;
  std::size_t packets = 0;
};

Stream MakeStream(const can::TiCanOptions& options) {
  std::mt19937_64 rng(1);
  Stream stream;
  for (std::uint32_t i = 0; i < 100; ++i) {
    const std::vector<std::uint8_t> packet = ti_mmwave::EncodeFramePacket(Frame64(i, rng));
    const auto frames = can::EncodeTiCanFrames(packet, options);
    stream.frames.insert(stream.frames.end(), frames->begin(), frames->end());
    stream.packet_bytes += packet.size();
    ++stream.packets;
  }
  return stream;
}

void BM_TiCanReassemble(benchmark::State& state) {
  can::TiCanOptions options;
  options.mode = state.range(0) == 0 ? can::TiCanMode::kFd : can::TiCanMode::kClassic;
  const Stream stream = MakeStream(options);
  for (auto _ : state) {
    can::TiCanReassembler reassembler(options);
    std::size_t packets = 0;
    for (const io::CanFrame& frame : stream.frames) {
      packets += reassembler.Push(frame, Timestamp(0)).has_value() ? 1 : 0;
    }
    packets += reassembler.Finish().has_value() ? 1 : 0;
    if (packets != stream.packets) state.SkipWithError("lost packets");
    benchmark::DoNotOptimize(packets);
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * stream.packet_bytes));
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * stream.packets));
}
BENCHMARK(BM_TiCanReassemble)->Arg(0)->Arg(1)->ArgName("classic");

void BM_TiCanReassembleAndDecode(benchmark::State& state) {
  const can::TiCanOptions options;
  const Stream stream = MakeStream(options);
  for (auto _ : state) {
    can::TiCanRadarDecoder decoder(options);
    std::size_t points = 0;
    for (const io::CanFrame& frame : stream.frames) {
      if (auto packet = decoder.Push(frame, Timestamp(0))) points += packet->frame.points.size();
    }
    benchmark::DoNotOptimize(points);
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * stream.packet_bytes));
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * stream.packets));
}
BENCHMARK(BM_TiCanReassembleAndDecode);

void BM_TiCanEncode(benchmark::State& state) {
  std::mt19937_64 rng(2);
  const std::vector<std::uint8_t> packet = ti_mmwave::EncodeFramePacket(Frame64(0, rng));
  const can::TiCanOptions options;
  for (auto _ : state) {
    auto frames = can::EncodeTiCanFrames(packet, options);
    benchmark::DoNotOptimize(frames);
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * packet.size()));
}
BENCHMARK(BM_TiCanEncode);

}  // namespace
