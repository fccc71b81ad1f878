#include "radcal/ti_mmwave/uart_frame_decoder.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <set>
#include <vector>

#include "radcal/ti_mmwave/frame_packet.hpp"
#include "radcal/ti_mmwave/host_timestamped_chunks.hpp"
#include "ti_mmwave_test_support.hpp"

namespace radcal::ti_mmwave {
namespace {

using io::HostTimestampedChunkReader;
using io::kHostChunkRecordSize;

using testing::AccountedBytes;
using testing::Decoded;
using testing::DecodeStream;
using testing::DecodeWhole;
using ::testing::ElementsAre;
using testing::ReadCapture;

constexpr const char* kXwr68xx = "xwr68xx_sdk3.3_oob_stream.dat";
constexpr const char* kXwr1642 = "xwr1642_sdk2.0_vital_signs.bin";
constexpr const char* kPeopleCounting = "iwr6843_people_counting_3d_sdk3.5.bin";
constexpr const char* kAwr1843Chunks = "awr1843_sdk3.6_host_timestamped_chunks.bin";

UartDecoderOptions PeopleCountingOptions() {
  UartDecoderOptions options;
  options.framing = UartFraming::kPeopleCounting;
  return options;
}

/// The raw UART bytes inside the chunk container, concatenated.
std::vector<std::uint8_t> Awr1843Uart() {
  const std::vector<std::uint8_t> container = ReadCapture(kAwr1843Chunks);
  std::vector<std::uint8_t> uart;
  for (std::size_t offset = 0; offset + kHostChunkRecordSize <= container.size();
       offset += kHostChunkRecordSize) {
    uart.insert(uart.end(), container.begin() + static_cast<std::ptrdiff_t>(offset + 8),
                container.begin() + static_cast<std::ptrdiff_t>(offset + kHostChunkRecordSize));
  }
  return uart;
}

std::vector<std::uint32_t> FrameNumbers(const Decoded& decoded) {
  std::vector<std::uint32_t> numbers;
  for (const UartFrame& frame : decoded.frames) numbers.push_back(frame.frame.frame_number);
  return numbers;
}

void ExpectSameOutput(const Decoded& expected, const Decoded& actual) {
  ASSERT_EQ(expected.frames.size(), actual.frames.size());
  for (std::size_t i = 0; i < expected.frames.size(); ++i) {
    EXPECT_EQ(expected.frames[i].frame, actual.frames[i].frame) << "frame " << i;
    EXPECT_EQ(expected.frames[i].arrival, actual.frames[i].arrival) << "frame " << i;
    EXPECT_EQ(expected.frames[i].tlv_types, actual.frames[i].tlv_types) << "frame " << i;
  }
  const UartDecoderStats& e = expected.stats;
  const UartDecoderStats& a = actual.stats;
  EXPECT_EQ(e.frames, a.frames);
  EXPECT_EQ(e.garbage_bytes, a.garbage_bytes);
  EXPECT_EQ(e.resyncs, a.resyncs);
  EXPECT_EQ(e.truncated_frames, a.truncated_frames);
  EXPECT_EQ(e.malformed_frames, a.malformed_frames);
  EXPECT_EQ(e.bad_headers, a.bad_headers);
  EXPECT_EQ(e.checksum_errors, a.checksum_errors);
  EXPECT_EQ(e.truncated_tail, a.truncated_tail);
  EXPECT_EQ(e.dropped_bytes, a.dropped_bytes);
  EXPECT_EQ(e.zero_object_frames, a.zero_object_frames);
  EXPECT_EQ(e.frame_number_gaps, a.frame_number_gaps);
  EXPECT_EQ(e.missing_frames, a.missing_frames);
  EXPECT_EQ(e.skipped_tlvs, a.skipped_tlvs);
  EXPECT_EQ(e.tlv_types_seen, a.tlv_types_seen);
}

TEST(UartFrameDecoderCapture, Xwr68xxSdk33) {
  RADCAL_SKIP_WITHOUT_TEST_DATA();
  const std::vector<std::uint8_t> bytes = ReadCapture(kXwr68xx);
  const Decoded decoded = DecodeWhole(bytes, UartDecoderOptions{});
  EXPECT_EQ(decoded.stats.frames, 101U);
  EXPECT_EQ(decoded.stats.truncated_frames + decoded.stats.malformed_frames +
                decoded.stats.bad_headers + decoded.stats.truncated_tail,
            0U);
  EXPECT_EQ(decoded.stats.garbage_bytes, 0U);
  EXPECT_EQ(decoded.stats.tlv_types_seen, (std::set<std::uint32_t>{1, 2, 6, 7}));
  EXPECT_EQ(decoded.stats.skipped_tlv_types, (std::set<std::uint32_t>{2, 6}));
  EXPECT_EQ(AccountedBytes(decoded), bytes.size());

  std::vector<std::uint32_t> zero_object;
  float quantum_mps = 1;
  for (const UartFrame& frame : decoded.frames) {
    EXPECT_EQ(frame.version, 0x03030002U);
    EXPECT_EQ(frame.platform, 0xA6843U);
    EXPECT_EQ(frame.packet_len % 32, 0U);
    if (frame.frame.points.empty()) {
      zero_object.push_back(frame.frame.frame_number);
      // The quirk: an empty point TLV, and no side info.
      EXPECT_THAT(frame.tlv_types, ::testing::Contains(1U));
      EXPECT_THAT(frame.tlv_types, ::testing::Not(::testing::Contains(7U)));
    } else {
      EXPECT_TRUE(frame.has_side_info);
    }
    for (const RadarPoint& point : frame.frame.points) {
      EXPECT_EQ(point.z_m, 0.0F);
      if (point.doppler_mps != 0) quantum_mps = std::min(quantum_mps, std::abs(point.doppler_mps));
    }
  }
  EXPECT_THAT(zero_object, ElementsAre(265, 266, 287, 293));
  EXPECT_EQ(decoded.stats.zero_object_frames, 4U);
  // Velocities are whole Doppler bins of about 0.125 m/s, from -8 to +7 bins.
  EXPECT_GT(quantum_mps, 0.12F);
  EXPECT_LT(quantum_mps, 0.13F);
  for (const UartFrame& frame : decoded.frames) {
    for (const RadarPoint& point : frame.frame.points) {
      const float bins = point.doppler_mps / quantum_mps;
      EXPECT_NEAR(bins, std::round(bins), 1e-5F);  // float rounding of one product
      EXPECT_GE(std::round(bins), -8.0F);
      EXPECT_LE(std::round(bins), 7.0F);
      EXPECT_GE(point.doppler_mps, -1.0014F);
      EXPECT_LE(point.doppler_mps, 0.8763F);
    }
  }
}

TEST(UartFrameDecoderCapture, Xwr1642Sdk20VitalSigns) {
  RADCAL_SKIP_WITHOUT_TEST_DATA();
  const std::vector<std::uint8_t> bytes = ReadCapture(kXwr1642);
  const Decoded decoded = DecodeWhole(bytes, UartDecoderOptions{});
  EXPECT_EQ(decoded.stats.frames, 248U);
  EXPECT_EQ(decoded.stats.truncated_frames + decoded.stats.malformed_frames +
                decoded.stats.bad_headers + decoded.stats.garbage_bytes,
            0U);
  EXPECT_EQ(decoded.stats.tlv_types_seen, (std::set<std::uint32_t>{2, 6}));
  EXPECT_EQ(decoded.stats.zero_object_frames, 0U);  // no point TLV at all in this lab
  EXPECT_EQ(decoded.stats.frame_number_gaps, 0U);
  for (const UartFrame& frame : decoded.frames) {
    EXPECT_EQ(frame.platform, 0xA1642U);
    EXPECT_TRUE(UsesQFormatPoints(frame.version));
    EXPECT_TRUE(frame.frame.points.empty());
  }
}

TEST(UartFrameDecoderCapture, PeopleCounting3d) {
  RADCAL_SKIP_WITHOUT_TEST_DATA();
  const std::vector<std::uint8_t> bytes = ReadCapture(kPeopleCounting);
  const Decoded decoded = DecodeWhole(bytes, PeopleCountingOptions());
  EXPECT_EQ(decoded.stats.frames, 992U);
  EXPECT_EQ(decoded.stats.checksum_errors, 0U);
  EXPECT_EQ(decoded.stats.bad_headers, 0U);
  EXPECT_EQ(decoded.stats.malformed_frames, 0U);
  EXPECT_EQ(decoded.stats.truncated_frames, 1U);
  ASSERT_EQ(decoded.drops.size(), 1U);
  EXPECT_EQ(decoded.drops[0].reason, DroppedPacket::Reason::kTruncated);
  EXPECT_EQ(decoded.drops[0].frame_number, 46U);
  EXPECT_EQ(decoded.drops[0].received_len, 82U);
  EXPECT_EQ(decoded.stats.frame_number_gaps, 1U);
  EXPECT_EQ(decoded.stats.missing_frames, 8U);
  EXPECT_EQ(decoded.stats.tlv_types_seen, (std::set<std::uint32_t>{6, 7, 8}));
  EXPECT_EQ(AccountedBytes(decoded), bytes.size());
  std::vector<std::uint32_t> expected_numbers;
  for (std::uint32_t n = 1; n <= 1000; ++n) {
    if (n < 46 || n > 53) expected_numbers.push_back(n);
  }
  EXPECT_EQ(FrameNumbers(decoded), expected_numbers);

  // Frame 1, point 0, read by hand from the capture: units {0.01 rad, 0.01 rad, 0.00028 m/s,
  // 0.00025 m, 0.04}, raw {el -22, az 21, doppler -249, range 6828, snr 269}.
  ASSERT_FALSE(decoded.frames[0].frame.points.empty());
  const RadarPoint& p = decoded.frames[0].frame.points[0];
  const double x = static_cast<double>(p.x_m), y = static_cast<double>(p.y_m),
               z = static_cast<double>(p.z_m);
  const double range_m = std::sqrt(x * x + y * y + z * z);
  EXPECT_NEAR(range_m, 6828 * 0.00025, 1e-5);  // float trig: ~1e-7 relative
  EXPECT_NEAR(std::atan2(x, y), 0.21, 1e-5);
  EXPECT_NEAR(std::asin(z / range_m), -0.22, 1e-5);
  EXPECT_NEAR(static_cast<double>(p.doppler_mps), -249 * 0.00028, 1e-6);
  EXPECT_NEAR(static_cast<double>(p.snr_db), 269 * 0.04, 1e-5);

  std::size_t with_targets = 0;
  for (const UartFrame& frame : decoded.frames) {
    if (frame.targets.empty()) continue;
    ++with_targets;
    for (const TrackedTarget& target : frame.targets) {
      EXPECT_TRUE(std::isfinite(target.position_m[1]));
      EXPECT_GE(target.confidence, 0.0F);
      EXPECT_LE(target.confidence, 1.0F);
    }
  }
  EXPECT_GT(with_targets, 0U);
}

TEST(UartFrameDecoderCapture, Awr1843HostTimestampedChunks) {
  RADCAL_SKIP_WITHOUT_TEST_DATA();
  Result<HostTimestampedChunkReader> reader =
      HostTimestampedChunkReader::Open(testing::CapturePath(kAwr1843Chunks));
  ASSERT_TRUE(reader.ok()) << reader.error().ToString();
  std::vector<UartFrame> frames;
  UartFrameDecoder decoder(UartDecoderOptions{},
                           [&frames](UartFrame&& frame) { frames.push_back(std::move(frame)); });
  ASSERT_TRUE(ReplayHostTimestampedChunks(*reader, decoder).ok());
  EXPECT_EQ(reader->records_read(), 1322U);
  const UartDecoderStats& stats = decoder.stats();
  EXPECT_EQ(stats.frames, 63U);
  // 82 packets cut by UART loss: 81 by the next magic word, the last by the end of the recording.
  EXPECT_EQ(stats.truncated_frames, 81U);
  EXPECT_EQ(stats.truncated_tail, 1U);
  EXPECT_EQ(stats.malformed_frames + stats.bad_headers, 0U);
  EXPECT_EQ(stats.frames + stats.truncated_frames + stats.truncated_tail, 145U);  // magic words
  EXPECT_EQ(stats.tlv_types_seen, (std::set<std::uint32_t>{1, 2, 3, 4, 6, 7, 9}));
  EXPECT_EQ(stats.skipped_tlv_types, (std::set<std::uint32_t>{2, 3, 4, 6, 9}));
  EXPECT_GE(stats.resyncs, 1U);  // the recording starts inside a packet
  EXPECT_EQ(
      stats.garbage_bytes + stats.dropped_bytes +
          [&frames] {
            std::uint64_t n = 0;
            for (const UartFrame& f : frames) n += f.packet_len;
            return n;
          }(),
      1322U * 1024U);

  // Stamps: host times of the records (ms since the epoch, within the recording) and increasing.
  const Timestamp first_record(1762374450909LL * 1'000'000);
  const Timestamp last_record(1762374479905LL * 1'000'000);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    EXPECT_GE(frames[i].frame.stamp, first_record);
    EXPECT_LE(frames[i].frame.stamp, last_record + std::chrono::milliseconds(12));
    EXPECT_EQ(frames[i].frame.stamp, frames[i].arrival);
    if (i > 0) {
      EXPECT_GT(frames[i].frame.stamp, frames[i - 1].frame.stamp);
    }
    EXPECT_EQ(frames[i].platform, 0xA1843U);
  }
}

TEST(UartFrameDecoder, RandomChunkSizesGiveIdenticalOutput) {
  RADCAL_SKIP_WITHOUT_TEST_DATA();
  struct Case {
    std::vector<std::uint8_t> bytes;
    UartDecoderOptions options;
  };
  const std::vector<Case> cases = {{ReadCapture(kXwr68xx), UartDecoderOptions{}},
                                   {ReadCapture(kXwr1642), UartDecoderOptions{}},
                                   {ReadCapture(kPeopleCounting), PeopleCountingOptions()},
                                   {Awr1843Uart(), UartDecoderOptions{}}};
  std::mt19937 rng(11);
  for (const Case& c : cases) {
    const Decoded whole = DecodeWhole(c.bytes, c.options);
    ASSERT_GT(whole.frames.size(), 60U);
    for (const std::size_t max_chunk : {std::size_t{1}, std::size_t{7}, std::size_t{4096}}) {
      std::uniform_int_distribution<std::size_t> size(1, max_chunk);
      const Decoded chunked = DecodeStream(c.bytes, c.options, [&] { return size(rng); });
      ExpectSameOutput(whole, chunked);
    }
  }
}

TEST(UartFrameDecoder, StampIsArrivalOfFirstByteAtLineRate) {
  std::vector<std::uint8_t> stream(123, 0x55);  // garbage first
  std::vector<std::size_t> starts;
  for (std::uint32_t n = 0; n < 5; ++n) {
    RadarFrame frame;
    frame.frame_number = n;
    frame.points.resize(n * 3);
    starts.push_back(stream.size());
    const std::vector<std::uint8_t> packet = EncodeFramePacket(frame);
    stream.insert(stream.end(), packet.begin(), packet.end());
  }
  const Decoded decoded = DecodeWhole(stream, UartDecoderOptions{});
  ASSERT_EQ(decoded.frames.size(), 5U);
  for (std::size_t i = 0; i < 5; ++i) {
    EXPECT_EQ(decoded.frames[i].arrival.ns(),
              static_cast<std::int64_t>(starts[i]) * testing::kExactByteNs);
  }
  EXPECT_EQ(decoded.stats.garbage_bytes, 123U);
  EXPECT_EQ(decoded.stats.resyncs, 1U);
  EXPECT_EQ(decoded.stats.zero_object_frames, 1U);
}

TEST(UartFrameDecoder, DefaultLineRateIs921600Baud8N1) {
  std::vector<std::uint8_t> stream(9216, 0x00);  // 0.1 s of garbage at 921600 baud
  const std::vector<std::uint8_t> packet = EncodeFramePacket(RadarFrame{});
  stream.insert(stream.end(), packet.begin(), packet.end());
  std::vector<UartFrame> frames;
  UartFrameDecoder decoder(UartDecoderOptions{},
                           [&frames](UartFrame&& f) { frames.push_back(std::move(f)); });
  decoder.Feed(stream, Timestamp(1'000'000'000));
  ASSERT_EQ(frames.size(), 1U);
  EXPECT_EQ(frames[0].arrival.ns(), 1'100'000'000);
}

TEST(UartFrameDecoder, GarbagePrefixesAreSkipped) {
  RADCAL_SKIP_WITHOUT_TEST_DATA();
  const std::vector<std::uint8_t> clean = ReadCapture(kXwr68xx);
  const Decoded expected = DecodeWhole(clean, UartDecoderOptions{});
  std::mt19937 rng(3);
  for (const std::size_t prefix : {1, 7, 8, 39, 1000, 70000}) {
    std::vector<std::uint8_t> stream(prefix);
    for (auto& b : stream) b = static_cast<std::uint8_t>(rng());
    // A partial magic word right before the real one must not hide it.
    if (prefix >= 3) std::copy(kMagicWord.begin(), kMagicWord.begin() + 3, stream.end() - 3);
    stream.insert(stream.end(), clean.begin(), clean.end());
    const Decoded decoded = DecodeStream(stream, UartDecoderOptions{}, [] { return 1500; });
    ASSERT_EQ(decoded.frames.size(), expected.frames.size()) << "prefix " << prefix;
    for (std::size_t i = 0; i < decoded.frames.size(); ++i) {
      EXPECT_EQ(decoded.frames[i].frame.points, expected.frames[i].frame.points);
    }
    EXPECT_EQ(decoded.stats.garbage_bytes, prefix);
    EXPECT_EQ(decoded.stats.resyncs, 1U);
    EXPECT_EQ(AccountedBytes(decoded), stream.size());
  }
}

TEST(UartFrameDecoder, CorruptedHugeLengthIsGarbageNotAWait) {
  RADCAL_SKIP_WITHOUT_TEST_DATA();
  const std::vector<std::uint8_t> clean = ReadCapture(kXwr68xx);
  std::vector<std::uint8_t> fake(kMagicWord.begin(), kMagicWord.end());
  fake.resize(40, 0);
  const std::uint32_t huge = 0x7FFFFFE0;
  std::memcpy(fake.data() + 12, &huge, 4);
  fake.insert(fake.end(), clean.begin(), clean.end());
  const Decoded decoded = DecodeStream(fake, UartDecoderOptions{}, [] { return 333; });
  EXPECT_EQ(decoded.stats.frames, 101U);
  EXPECT_EQ(decoded.stats.bad_headers, 1U);
  EXPECT_EQ(decoded.stats.garbage_bytes, 32U);  // the fake header after its magic word
  ASSERT_FALSE(decoded.drops.empty());
  EXPECT_EQ(decoded.drops[0].reason, DroppedPacket::Reason::kBadHeader);
}

TEST(UartFrameDecoder, PlausibleWrongLengthIsCutByTheNextMagicWord) {
  RADCAL_SKIP_WITHOUT_TEST_DATA();
  const std::vector<std::uint8_t> clean = ReadCapture(kXwr68xx);
  RadarFrame frame;
  frame.points.resize(4);
  std::vector<std::uint8_t> stream = EncodeFramePacket(frame);
  const std::uint32_t wrong = 64 * 1024;  // valid-looking, far longer than the packet
  std::memcpy(stream.data() + 12, &wrong, 4);
  stream.insert(stream.end(), clean.begin(), clean.end());
  const Decoded decoded = DecodeStream(stream, UartDecoderOptions{}, [] { return 4096; });
  EXPECT_EQ(decoded.stats.frames, 101U);
  EXPECT_EQ(decoded.stats.truncated_frames, 1U);
}

TEST(UartFrameDecoder, LongPacketWithoutMagicIsBoundedAndDropped) {
  UartDecoderOptions options;
  options.max_packet_len = 4096;
  RadarFrame frame;
  frame.points.resize(2);
  std::vector<std::uint8_t> stream = EncodeFramePacket(frame);
  const std::uint32_t length = 4096;
  std::memcpy(stream.data() + 12, &length, 4);
  stream.resize(200'000, 0xAA);  // no magic word anywhere
  const std::vector<std::uint8_t> good = EncodeFramePacket(frame);
  stream.insert(stream.end(), good.begin(), good.end());
  const Decoded decoded = DecodeStream(stream, options, [] { return 50'000; });
  EXPECT_EQ(decoded.stats.malformed_frames, 1U);
  EXPECT_EQ(decoded.stats.frames, 1U);
  EXPECT_EQ(AccountedBytes(decoded), stream.size());
}

TEST(UartFrameDecoder, TruncatedTailIsCountedAtFinish) {
  RADCAL_SKIP_WITHOUT_TEST_DATA();
  const std::vector<std::uint8_t> clean = ReadCapture(kXwr68xx);
  const std::vector<std::uint8_t> cut(clean.begin(), clean.end() - 100);
  const Decoded decoded = DecodeStream(cut, UartDecoderOptions{}, [] { return 64; });
  EXPECT_EQ(decoded.stats.frames, 100U);
  EXPECT_EQ(decoded.stats.truncated_tail, 1U);
  ASSERT_EQ(decoded.drops.size(), 1U);
  EXPECT_EQ(decoded.drops[0].reason, DroppedPacket::Reason::kEndOfStream);
  EXPECT_EQ(AccountedBytes(decoded), cut.size());
}

TEST(UartFrameDecoder, SingleBitFlipsLoseAtMostTheHitFrame) {
  RADCAL_SKIP_WITHOUT_TEST_DATA();
  const std::vector<std::uint8_t> clean = ReadCapture(kXwr68xx);
  const Decoded expected = DecodeWhole(clean, UartDecoderOptions{});
  std::vector<std::size_t> starts{0};
  for (const UartFrame& f : expected.frames) starts.push_back(starts.back() + f.packet_len);
  std::mt19937 rng(5);
  std::uniform_int_distribution<std::size_t> where(0, clean.size() - 1);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<std::uint8_t> stream = clean;
    const std::size_t byte = where(rng);
    stream[byte] ^= static_cast<std::uint8_t>(1U << (rng() % 8));
    const std::size_t hit = static_cast<std::size_t>(
        std::upper_bound(starts.begin(), starts.end(), byte) - starts.begin() - 1);
    const Decoded decoded = DecodeStream(stream, UartDecoderOptions{}, [] { return 777; });
    EXPECT_EQ(AccountedBytes(decoded), stream.size());
    // Every frame but the hit one comes out unchanged; the hit one is either emitted from the same
    // place in the stream (a flipped value, which this framing cannot detect) or lost and counted
    // (a flipped magic word makes its bytes garbage).
    const std::uint64_t errors = decoded.stats.truncated_frames + decoded.stats.malformed_frames +
                                 decoded.stats.bad_headers + decoded.stats.garbage_bytes;
    std::size_t k = 0;
    for (std::size_t i = 0; i < expected.frames.size(); ++i) {
      if (i == hit) {
        if (k < decoded.frames.size() && decoded.frames[k].arrival == expected.frames[i].arrival) {
          ++k;
        } else {
          EXPECT_GE(errors, 1U) << "flip at byte " << byte;
        }
        continue;
      }
      ASSERT_LT(k, decoded.frames.size()) << "flip at byte " << byte;
      EXPECT_EQ(decoded.frames[k].frame, expected.frames[i].frame) << "flip at byte " << byte;
      ++k;
    }
    EXPECT_EQ(k, decoded.frames.size());
  }
}

TEST(UartFrameDecoder, ManyRandomFlipsDoNotBreakAccounting) {
  RADCAL_SKIP_WITHOUT_TEST_DATA();
  for (const char* name : {kXwr68xx, kPeopleCounting}) {
    std::vector<std::uint8_t> stream = ReadCapture(name);
    std::mt19937 rng(9);
    for (int i = 0; i < 300; ++i) {
      stream[rng() % stream.size()] ^= static_cast<std::uint8_t>(1U << (rng() % 8));
    }
    const UartDecoderOptions options =
        name == kPeopleCounting ? PeopleCountingOptions() : UartDecoderOptions{};
    const Decoded decoded = DecodeStream(stream, options, [&rng] { return 1 + rng() % 3000; });
    EXPECT_EQ(AccountedBytes(decoded), stream.size());
    EXPECT_GT(decoded.stats.frames, 0U);
    EXPECT_GT(
        decoded.stats.truncated_frames + decoded.stats.malformed_frames + decoded.stats.bad_headers,
        0U);
  }
}

TEST(UartFrameDecoder, PeopleCountingChecksumErrorsAreCounted) {
  RADCAL_SKIP_WITHOUT_TEST_DATA();
  std::vector<std::uint8_t> stream = ReadCapture(kPeopleCounting);
  stream[30] ^= 0x01;  // chirp margin of frame 1: only the checksum can notice
  const Decoded decoded = DecodeWhole(stream, PeopleCountingOptions());
  EXPECT_EQ(decoded.stats.checksum_errors, 1U);
  EXPECT_EQ(decoded.stats.bad_headers, 1U);
  EXPECT_EQ(decoded.stats.frames, 991U);
  EXPECT_EQ(decoded.frames.front().frame.frame_number, 2U);
}

TEST(UartFrameDecoder, EncodedStreamRoundTrips) {
  std::mt19937 rng(2);
  std::vector<RadarFrame> frames;
  std::vector<std::uint8_t> stream;
  for (std::uint32_t n = 0; n < 50; ++n) {
    RadarFrame frame;
    frame.frame_number = 1000 + n + (n >= 30 ? 3 : 0);  // one gap of 3 frames
    std::uniform_real_distribution<float> value(-50.0F, 50.0F);
    for (std::size_t i = 0; i < rng() % 80; ++i) {
      frame.points.push_back(
          RadarPoint{value(rng), value(rng), value(rng), value(rng),
                     DecibelsFromTenths(static_cast<std::int16_t>(rng() % 500)),
                     DecibelsFromTenths(static_cast<std::int16_t>(rng() % 500))});
    }
    frames.push_back(frame);
    const std::vector<std::uint8_t> packet = EncodeFramePacket(frame);
    stream.insert(stream.end(), packet.begin(), packet.end());
  }
  const Decoded decoded =
      DecodeStream(stream, UartDecoderOptions{}, [&rng] { return 1 + rng() % 900; });
  ASSERT_EQ(decoded.frames.size(), frames.size());
  for (std::size_t i = 0; i < frames.size(); ++i) {
    RadarFrame expected = frames[i];
    expected.stamp = decoded.frames[i].frame.stamp;
    EXPECT_EQ(decoded.frames[i].frame, expected);
  }
  EXPECT_EQ(decoded.stats.frame_number_gaps, 1U);
  EXPECT_EQ(decoded.stats.missing_frames, 3U);
}

TEST(UartDecoderOptions, Validation) {
  std::string error;
  EXPECT_TRUE(UartDecoderOptions{}.IsValid(&error));
  UartDecoderOptions options;
  options.max_packet_len = 16;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_THAT(error, ::testing::HasSubstr("max_packet_len"));
  options = {};
  options.baud_rate = 0;
  EXPECT_FALSE(options.IsValid(&error));
  options = {};
  options.refine_stamps = true;
  options.clock.min_samples = 1;
  EXPECT_FALSE(options.IsValid(&error));
}

}  // namespace
}  // namespace radcal::ti_mmwave
