#include "radcal/can/ti_can_reassembler.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <random>
#include <set>

#include "../support/test_data.hpp"
#include "can_test_support.hpp"
#include "radcal/can/ti_can_encoder.hpp"
#include "radcal/can/ti_can_radar_decoder.hpp"
#include "radcal/ti_mmwave/frame_packet.hpp"

namespace radcal::can {
namespace {

using testing::RandomRadarFrame;
using testing::RecordsOf;
using Records = std::vector<io::CandumpRecord>;

struct Decoded {
  std::vector<RadarFrame> frames;
  TiCanRadarDecoderStats stats;
};

Decoded DecodeAll(const Records& records, const TiCanOptions& options, bool finish = true) {
  TiCanRadarDecoder decoder(options);
  Decoded out;
  for (const io::CandumpRecord& record : records) {
    if (auto packet = decoder.Push(record.frame, record.stamp)) {
      out.frames.push_back(packet->frame);
    }
  }
  if (finish) {
    if (auto packet = decoder.Finish()) out.frames.push_back(packet->frame);
  }
  out.stats = decoder.stats();
  return out;
}

/// Five frames with 10 points each (TLV 1 payload = 64 + 64 + 32 bytes, no padding) except the
/// third, which has 3 (so it has padding): the per-packet frame lists are
///   10 points: C1 D1h D1 D1 D1 D7h D7            (7 frames)
///    3 points: C1 D1h D1 D7h D7 B1               (6 frames)
struct Stream {
  std::vector<RadarFrame> frames;
  std::vector<Records> packets;  // the CAN frames of each radar frame

  Records Flat() const {
    Records flat;
    for (const Records& packet : packets) flat.insert(flat.end(), packet.begin(), packet.end());
    return flat;
  }
  std::vector<RadarFrame> Without(std::size_t index) const {
    std::vector<RadarFrame> kept = frames;
    kept.erase(kept.begin() + static_cast<std::ptrdiff_t>(index));
    return kept;
  }
};

Stream MakeStream(const TiCanOptions& options, std::uint64_t seed = 7) {
  std::mt19937_64 rng(seed);
  Stream stream;
  for (std::uint32_t i = 0; i < 5; ++i) {
    stream.frames.push_back(RandomRadarFrame(rng, 100 + i, i == 2 ? 3 : 10));
    stream.packets.push_back(RecordsOf(stream.frames.back(), options));
  }
  return stream;
}

TEST(TiCanRoundTrip, RandomFramesDecodeBitExactlyInEveryMode) {
  for (const TiCanMode mode : {TiCanMode::kFd, TiCanMode::kClassic}) {
    for (const std::uint32_t offset : {0x000U, 0x500U, 0x700U}) {
      SCOPED_TRACE(std::string(ToString(mode)) + " offset " + std::to_string(offset));
      TiCanOptions options;
      options.mode = mode;
      options.sensor_offset = offset;
      std::mt19937_64 rng(offset + (mode == TiCanMode::kFd ? 1 : 2));
      std::uniform_int_distribution<std::size_t> num_points(0, 120);
      std::vector<RadarFrame> frames;
      Records records;
      for (std::uint32_t i = 0; i < 200; ++i) {
        // Every tenth frame is empty (the zero-object quirk), the rest have 0..120 points.
        frames.push_back(RandomRadarFrame(rng, i, i % 10 == 0 ? 0 : num_points(rng)));
        const Records frame_records = RecordsOf(frames.back(), options);
        records.insert(records.end(), frame_records.begin(), frame_records.end());
      }
      const Decoded decoded = DecodeAll(records, options);
      EXPECT_EQ(decoded.frames, frames);  // points, frame numbers and stamps, bit for bit
      const TiCanReassemblerStats& stats = decoded.stats.reassembly;
      EXPECT_EQ(stats.frames, records.size());
      EXPECT_EQ(stats.packets, frames.size());
      EXPECT_EQ(stats.foreign_frames + stats.other_sensor_frames + stats.duplicate_frames +
                    stats.orphan_frames + stats.AbandonedPackets(),
                0U);
      EXPECT_EQ(decoded.stats.decoded_packets, frames.size());
      EXPECT_EQ(decoded.stats.decode_errors, 0U);
      EXPECT_EQ(decoded.stats.frame_number_gaps, 0U);
    }
  }
}

TEST(TiCanRoundTrip, PacketBytesComeBackExactlyIncludingPadding) {
  std::mt19937_64 rng(3);
  const TiCanOptions options;
  TiCanReassembler reassembler(options);
  for (std::uint32_t i = 0; i < 50; ++i) {
    const RadarFrame frame = RandomRadarFrame(rng, i, i * 3);
    const std::vector<std::uint8_t> packet = ti_mmwave::EncodeFramePacket(frame);
    const auto can_frames = EncodeTiCanFrames(packet, options);
    ASSERT_TRUE(can_frames.ok());
    std::optional<TiCanPacket> out;
    for (std::size_t k = 0; k < can_frames->size(); ++k) {
      out = reassembler.Push((*can_frames)[k], Timestamp(1000 * i + k));
      if (k + 1 < can_frames->size()) {
        ASSERT_FALSE(out.has_value()) << "emitted early";
      }
    }
    ASSERT_TRUE(out.has_value());
    EXPECT_EQ(out->bytes, packet);
    EXPECT_EQ(out->stamp, Timestamp(1000 * i));  // arrival of the header frame
  }
}

/// The real SDK 3.3 capture (TLV types 1, 7, 2, 6 and zero-object frames): every packet cut out
/// of the UART stream travels over CAN-FD and comes back byte for byte.
TEST(TiCanRoundTrip, RealCapturePacketsSurviveCan) {
  RADCAL_SKIP_WITHOUT_TEST_DATA();
  std::ifstream in(radcal::testing::TestDataPath("ti-uart/xwr68xx_sdk3.3_oob_stream.dat"),
                   std::ios::binary);
  ASSERT_TRUE(in.good());
  const std::vector<std::uint8_t> stream((std::istreambuf_iterator<char>(in)),
                                         std::istreambuf_iterator<char>());
  std::vector<std::vector<std::uint8_t>> packets;
  const auto& magic = ti_mmwave::kMagicWord;
  for (auto it = std::search(stream.begin(), stream.end(), magic.begin(), magic.end());
       it != stream.end(); it = std::search(it + 1, stream.end(), magic.begin(), magic.end())) {
    const std::span<const std::uint8_t> rest(&*it, static_cast<std::size_t>(stream.end() - it));
    const auto header = ti_mmwave::DecodeFrameHeader(rest);
    if (!header.ok() || header->total_packet_len > rest.size()) continue;
    packets.emplace_back(rest.begin(), rest.begin() + header->total_packet_len);
  }
  ASSERT_EQ(packets.size(), 101U);  // the README's count

  for (const TiCanMode mode : {TiCanMode::kFd, TiCanMode::kClassic}) {
    TiCanOptions options;
    options.mode = mode;
    TiCanReassembler reassembler(options);
    std::size_t matched = 0;
    std::size_t index = 0;
    for (const auto& packet : packets) {
      const auto frames = EncodeTiCanFrames(packet, options);
      ASSERT_TRUE(frames.ok()) << frames.error().ToString();
      for (const io::CanFrame& frame : *frames) {
        if (auto out = reassembler.Push(frame, Timestamp(0))) {
          matched += out->bytes == packets[index] ? 1 : 0;
          ++index;
        }
      }
    }
    if (auto out = reassembler.Finish()) matched += out->bytes == packets[index] ? 1 : 0;
    EXPECT_EQ(matched, packets.size()) << ToString(mode);
    EXPECT_EQ(reassembler.stats().AbandonedPackets(), 0U);
  }
}

// ---- faults: each injected into the stream of five good frames ----

TEST(TiCanFaults, LostHeaderFrameLosesOnlyItsPacket) {
  const TiCanOptions options;
  Stream stream = MakeStream(options);
  const std::size_t frames_in_packet = stream.packets[1].size();
  stream.packets[1].erase(stream.packets[1].begin());
  const Decoded decoded = DecodeAll(stream.Flat(), options);
  EXPECT_EQ(decoded.frames, stream.Without(1));
  EXPECT_EQ(decoded.stats.reassembly.orphan_frames, frames_in_packet - 1);
  EXPECT_EQ(decoded.stats.reassembly.AbandonedPackets(), 0U);
  EXPECT_EQ(decoded.stats.frame_number_gaps, 1U);
}

TEST(TiCanFaults, LostPayloadFrameIsASequenceError) {
  const TiCanOptions options;
  Stream stream = MakeStream(options);
  // C1 D1h D1(64) [D1(64) lost] D1(32) D7h D7: the 32-byte frame comes where 64 are due.
  stream.packets[3].erase(stream.packets[3].begin() + 3);
  const Decoded decoded = DecodeAll(stream.Flat(), options);
  EXPECT_EQ(decoded.frames, stream.Without(3));
  EXPECT_EQ(decoded.stats.reassembly.sequence_errors, 1U);
  EXPECT_EQ(decoded.stats.reassembly.orphan_frames, 2U);  // D7h D7
  EXPECT_EQ(decoded.stats.reassembly.AbandonedPackets(), 1U);
}

TEST(TiCanFaults, LostLastFrameIsInterruptedByTheNextHeader) {
  const TiCanOptions options;
  for (const std::size_t victim : {std::size_t{0}, std::size_t{2}}) {  // D7 payload; B1 padding
    Stream stream = MakeStream(options);
    stream.packets[victim].pop_back();
    const Decoded decoded = DecodeAll(stream.Flat(), options);
    EXPECT_EQ(decoded.frames, stream.Without(victim));
    EXPECT_EQ(decoded.stats.reassembly.interrupted_packets, 1U);
    EXPECT_EQ(decoded.stats.reassembly.orphan_frames, 0U);
    EXPECT_EQ(decoded.stats.reassembly.AbandonedPackets(), 1U);
  }
}

TEST(TiCanFaults, TruncatedStreamIsCountedAtTheEnd) {
  const TiCanOptions options;
  Stream stream = MakeStream(options);
  stream.packets[4].resize(4);
  const Decoded open = DecodeAll(stream.Flat(), options, /*finish=*/false);
  EXPECT_EQ(open.stats.reassembly.truncated_packets, 0U);
  const Decoded decoded = DecodeAll(stream.Flat(), options);
  EXPECT_EQ(decoded.frames, stream.Without(4));
  EXPECT_EQ(decoded.stats.reassembly.truncated_packets, 1U);
  EXPECT_EQ(decoded.stats.reassembly.AbandonedPackets(), 1U);
}

TEST(TiCanFaults, DuplicatedHeaderOrTlvHeaderIsDroppedAndCostsNothing) {
  const TiCanOptions options;
  for (const std::size_t position : {std::size_t{0}, std::size_t{1}, std::size_t{5}}) {
    Stream stream = MakeStream(options);
    auto& packet = stream.packets[1];
    packet.insert(packet.begin() + static_cast<std::ptrdiff_t>(position), packet[position]);
    const Decoded decoded = DecodeAll(stream.Flat(), options);
    EXPECT_EQ(decoded.frames, stream.frames) << "position " << position;
    EXPECT_EQ(decoded.stats.reassembly.duplicate_frames, 1U);
    EXPECT_EQ(decoded.stats.reassembly.AbandonedPackets(), 0U);
  }
}

TEST(TiCanFaults, DuplicatedPayloadFrameIsASequenceError) {
  const TiCanOptions options;
  Stream stream = MakeStream(options);
  auto& packet = stream.packets[3];
  // C1 D1h D1a D1a' D1b D1c D7h D7: D1a' is taken for D1b, then D1b (64) comes where 32 are due.
  packet.insert(packet.begin() + 3, packet[2]);
  const Decoded decoded = DecodeAll(stream.Flat(), options);
  EXPECT_EQ(decoded.frames, stream.Without(3));
  EXPECT_EQ(decoded.stats.reassembly.sequence_errors, 1U);
  EXPECT_EQ(decoded.stats.reassembly.orphan_frames, 3U);  // D1c D7h D7
  EXPECT_EQ(decoded.stats.reassembly.duplicate_frames, 0U);
}

TEST(TiCanFaults, DuplicatedLastFrameIsAnOrphan) {
  const TiCanOptions options;
  Stream stream = MakeStream(options);
  stream.packets[2].push_back(stream.packets[2].back());  // the B1 padding frame, twice
  const Decoded decoded = DecodeAll(stream.Flat(), options);
  EXPECT_EQ(decoded.frames, stream.frames);
  EXPECT_EQ(decoded.stats.reassembly.orphan_frames, 1U);
  EXPECT_EQ(decoded.stats.reassembly.AbandonedPackets(), 0U);
}

TEST(TiCanFaults, ForeignFramesInterleavedAreIgnored) {
  const TiCanOptions options;
  Stream stream = MakeStream(options);
  io::CanFrame standard;  // 11-bit 0x0C1: not the scheme, which is 29-bit
  standard.id = 0xC1;
  standard.len = 8;
  io::CanFrame extended;
  extended.id = 0x18FF0001;
  extended.extended = true;
  extended.len = 3;
  io::CanFrame remote = standard;
  remote.extended = true;
  remote.rtr = true;
  remote.len = 0;
  io::CanFrame error;
  error.error_frame = true;
  error.id = 0x4;
  error.len = 8;
  auto& packet = stream.packets[1];
  for (const io::CanFrame& foreign : {standard, extended, remote, error}) {
    packet.insert(packet.begin() + 3, {packet[3].stamp, "can0", foreign});
  }
  const Decoded decoded = DecodeAll(stream.Flat(), options);
  EXPECT_EQ(decoded.frames, stream.frames);
  EXPECT_EQ(decoded.stats.reassembly.foreign_frames, 4U);
  EXPECT_EQ(decoded.stats.reassembly.AbandonedPackets(), 0U);
}

TEST(TiCanFaults, AnotherSensorInterleavedFrameByFrameIsSeparated) {
  TiCanOptions ours;
  TiCanOptions theirs;
  theirs.sensor_offset = 0x100;
  const Stream stream = MakeStream(ours, 7);
  const Stream other = MakeStream(theirs, 8);
  // Interleave the two buses' frames one by one.
  const Records a = stream.Flat();
  const Records b = other.Flat();
  Records mixed;
  for (std::size_t i = 0; i < std::max(a.size(), b.size()); ++i) {
    if (i < a.size()) mixed.push_back(a[i]);
    if (i < b.size()) mixed.push_back(b[i]);
  }
  const Decoded decoded_ours = DecodeAll(mixed, ours);
  EXPECT_EQ(decoded_ours.frames, stream.frames);
  EXPECT_EQ(decoded_ours.stats.reassembly.other_sensor_frames, b.size());
  EXPECT_EQ(decoded_ours.stats.reassembly.AbandonedPackets(), 0U);
  const Decoded decoded_theirs = DecodeAll(mixed, theirs);
  EXPECT_EQ(decoded_theirs.frames, other.frames);
  EXPECT_EQ(decoded_theirs.stats.reassembly.other_sensor_frames, a.size());
}

TEST(TiCanFaults, InconsistentTlvHeaderAbandonsThePacket) {
  const TiCanOptions options;
  for (const int field : {0, 4}) {  // type byte; length byte
    Stream stream = MakeStream(options);
    io::CanFrame& tlv_header = stream.packets[1][1].frame;  // D1h
    tlv_header.data[field] = field == 0 ? 2 : 0xF0;         // type 2 on 0xD1; length 240 > room
    const Decoded decoded = DecodeAll(stream.Flat(), options);
    EXPECT_EQ(decoded.frames, stream.Without(1));
    EXPECT_EQ(decoded.stats.reassembly.inconsistent_tlvs, 1U);
    EXPECT_EQ(decoded.stats.reassembly.orphan_frames, 5U);  // D1 D1 D1 D7h D7
  }
}

TEST(TiCanFaults, ImpossibleHeaderIsRejectedBeforeAnyPayload) {
  const TiCanOptions options;
  Stream stream = MakeStream(options);
  io::CanFrame& header = stream.packets[1][0].frame;
  header.data[12] = 0;  // totalPacketLen = 1 MiB (a multiple of 32) > max_packet_bytes
  header.data[13] = 0;
  header.data[14] = 0x10;
  header.data[15] = 0;
  const Decoded decoded = DecodeAll(stream.Flat(), options);
  EXPECT_EQ(decoded.frames, stream.Without(1));
  EXPECT_EQ(decoded.stats.reassembly.bad_headers, 1U);
  EXPECT_EQ(decoded.stats.reassembly.orphan_frames, 6U);
}

TEST(TiCanFaults, PacketThatReassemblesButDoesNotDecodeIsCounted) {
  const TiCanOptions options;
  Stream stream = MakeStream(options);
  stream.packets[1][0].frame.data[28] = 9;  // numDetectedObj 9 while TLV 1 holds 10 points
  TiCanRadarDecoder decoder(options);
  std::vector<RadarFrame> out;
  for (const io::CandumpRecord& record : stream.Flat()) {
    if (auto packet = decoder.Push(record.frame, record.stamp)) out.push_back(packet->frame);
  }
  if (auto packet = decoder.Finish()) out.push_back(packet->frame);
  EXPECT_EQ(out, stream.Without(1));
  EXPECT_EQ(decoder.stats().reassembly.packets, 5U);
  EXPECT_EQ(decoder.stats().decode_errors, 1U);
  ASSERT_TRUE(decoder.last_decode_error().has_value());
  EXPECT_EQ(decoder.last_decode_error()->code, ErrorCode::kParseError);
}

TEST(TiCanFaults, ClassicFramesAreNotAcceptedByAnFdReassembler) {
  TiCanOptions classic;
  classic.mode = TiCanMode::kClassic;
  const Stream stream = MakeStream(classic);
  const Decoded decoded = DecodeAll(stream.Flat(), TiCanOptions{});
  EXPECT_TRUE(decoded.frames.empty());
  // Each packet starts with the 8-byte magic frame where a 48-byte header frame is due.
  EXPECT_EQ(decoded.stats.reassembly.sequence_errors, 5U);
  const Decoded fd_as_classic = DecodeAll(MakeStream(TiCanOptions{}).Flat(), classic);
  EXPECT_TRUE(fd_as_classic.frames.empty());
  EXPECT_EQ(fd_as_classic.stats.reassembly.sequence_errors, 5U);
}

// Classic frames, 10 points: the packet ends with the 40-byte TLV 7 payload in five 8-byte
// frames and has no padding, so a repeated frame inside it would fill the length as well.
TEST(TiCanHeldBack, PacketEndingInEqualFramesWaitsForTheNextHeader) {
  TiCanOptions options;
  options.mode = TiCanMode::kClassic;
  const Stream stream = MakeStream(options);
  TiCanRadarDecoder decoder(options);
  std::vector<std::size_t> emitted_at;  // index of the frame whose Push released each packet
  const Records flat = stream.Flat();
  for (std::size_t i = 0; i < flat.size(); ++i) {
    if (decoder.Push(flat[i].frame, flat[i].stamp)) emitted_at.push_back(i);
  }
  const auto last = decoder.Finish();
  ASSERT_TRUE(last.has_value());
  EXPECT_EQ(last->frame, stream.frames[4]);
  // Packets 0, 1, 3 come out with the next header; packet 2 (with padding) at its last frame.
  const std::size_t start1 = stream.packets[0].size();
  const std::size_t start2 = start1 + stream.packets[1].size();
  const std::size_t start3 = start2 + stream.packets[2].size();
  const std::size_t start4 = start3 + stream.packets[3].size();
  EXPECT_EQ(emitted_at, (std::vector<std::size_t>{start1, start2, start3 - 1, start4}));
}

TEST(TiCanHeldBack, RepeatInsideTheLastPayloadIsCaughtByTheTrailingFrame) {
  TiCanOptions options;
  options.mode = TiCanMode::kClassic;
  Stream stream = MakeStream(options);
  auto& packet = stream.packets[1];
  packet.insert(packet.end() - 3, *(packet.end() - 3));  // third of the five D7 payload frames
  const Decoded decoded = DecodeAll(stream.Flat(), options);
  EXPECT_EQ(decoded.frames, stream.Without(1));
  EXPECT_EQ(decoded.stats.reassembly.sequence_errors, 1U);
  EXPECT_EQ(decoded.stats.reassembly.orphan_frames, 0U);
  EXPECT_EQ(decoded.stats.reassembly.packets, 4U);

  Stream last_repeated = MakeStream(options);
  last_repeated.packets[1].push_back(last_repeated.packets[1].back());
  const Decoded harmless = DecodeAll(last_repeated.Flat(), options);
  EXPECT_EQ(harmless.frames, last_repeated.frames);
  EXPECT_EQ(harmless.stats.reassembly.duplicate_frames, 1U);
}

TEST(TiCanHeldBack, AFrameOnAnotherIdentifierReleasesThePacket) {
  TiCanOptions options;
  options.mode = TiCanMode::kClassic;
  Stream stream = MakeStream(options);
  // Packet 1 is held back; packet 2 loses its magic frame, so a header continuation comes next.
  const std::size_t lost_packet_frames = stream.packets[2].size();
  stream.packets[2].erase(stream.packets[2].begin());
  const Decoded decoded = DecodeAll(stream.Flat(), options);
  EXPECT_EQ(decoded.frames, stream.Without(2));
  EXPECT_EQ(decoded.stats.reassembly.sequence_errors, 0U);
  EXPECT_EQ(decoded.stats.reassembly.orphan_frames, lost_packet_frames - 1);
}

/// Random faults over a long stream, at most one per packet (a lost frame, a duplicated frame or
/// a foreign frame, anywhere in the packet): every emitted frame equals its original, every packet
/// without a loss or duplicate is decoded, no packet that lost a frame is emitted. (A loss AND a
/// duplicate in the same segment cancel out in the bookkeeping: without a sequence counter that
/// is undetectable, see ti_can_reassembler.hpp.)
TEST(TiCanFaults, RandomSingleFaultsNeverEmitACorruptFrame) {
  for (const TiCanMode mode : {TiCanMode::kFd, TiCanMode::kClassic}) {
    TiCanOptions options;
    options.mode = mode;
    std::mt19937_64 rng(mode == TiCanMode::kFd ? 11 : 12);
    std::uniform_int_distribution<std::size_t> num_points(0, 40);
    std::uniform_int_distribution<int> fault_kind(0,
                                                  5);  // 0 lost, 1 duplicated, 2 foreign, else none
    std::vector<RadarFrame> frames;
    std::set<std::uint32_t> clean;
    std::set<std::uint32_t> lost_a_frame;
    Records faulty;
    for (std::uint32_t i = 0; i < 400; ++i) {
      frames.push_back(RandomRadarFrame(rng, i, num_points(rng)));
      Records packet = RecordsOf(frames.back(), options);
      const std::size_t position =
          std::uniform_int_distribution<std::size_t>(0, packet.size() - 1)(rng);
      const auto at = packet.begin() + static_cast<std::ptrdiff_t>(position);
      switch (fault_kind(rng)) {
        case 0:
          packet.erase(at);
          lost_a_frame.insert(i);
          break;
        case 1:
          packet.insert(at, *at);
          break;
        case 2: {
          io::CanFrame foreign;
          foreign.id = 0x0CF00400;
          foreign.extended = true;
          foreign.len = 8;
          packet.insert(at, {at->stamp, "can0", foreign});
          clean.insert(i);
          break;
        }
        default:
          clean.insert(i);
      }
      faulty.insert(faulty.end(), packet.begin(), packet.end());
    }
    const Decoded decoded = DecodeAll(faulty, options);
    std::set<std::uint32_t> emitted;
    for (const RadarFrame& frame : decoded.frames) {
      ASSERT_LT(frame.frame_number, frames.size());
      EXPECT_EQ(frame, frames[frame.frame_number]) << "corrupt frame " << frame.frame_number;
      emitted.insert(frame.frame_number);
    }
    for (const std::uint32_t i : clean) EXPECT_TRUE(emitted.contains(i)) << "lost " << i;
    for (const std::uint32_t i : lost_a_frame) EXPECT_FALSE(emitted.contains(i)) << "emitted " << i;
    EXPECT_GT(clean.size(), 200U);
    EXPECT_GT(lost_a_frame.size(), 40U);
    EXPECT_EQ(decoded.stats.decode_errors, 0U);
    EXPECT_EQ(decoded.stats.reassembly.packets, emitted.size());
  }
}

}  // namespace
}  // namespace radcal::can
