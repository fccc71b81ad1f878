#include "radcal/replay/radar_log.hpp"

#include <array>
#include <cassert>
#include <cmath>
#include <fstream>

#include "radcal/can/ti_can_radar_decoder.hpp"
#include "radcal/io/candump.hpp"
#include "radcal/io/chunked_byte_reader.hpp"
#include "radcal/io/host_timestamped_chunks.hpp"
#include "radcal/io/radar_csv.hpp"
#include "radcal/rosbag/bag.hpp"
#include "radcal/rosbag/point_cloud2.hpp"
#include "radcal/rosbag/radar_scan_reader.hpp"
#include "radcal/ti_mmwave/frame_packet.hpp"
#include "radcal/ti_mmwave/host_timestamped_chunks.hpp"
#include "radcal/ti_mmwave/uart_frame_decoder.hpp"

namespace radcal::replay {
namespace {

constexpr std::array<std::pair<RadarLogFormat, const char*>, 6> kFormatNames = {{
    {RadarLogFormat::kAuto, "auto"},
    {RadarLogFormat::kCsv, "csv"},
    {RadarLogFormat::kTiUart, "ti-uart"},
    {RadarLogFormat::kTiChunks, "ti-chunks"},
    {RadarLogFormat::kCandump, "candump"},
    {RadarLogFormat::kRosbag, "rosbag"},
}};

// A plausible host time in ms since the epoch: 2000-01-01 .. 2100-01-01.
bool IsPlausibleEpochMs(std::uint64_t ms) {
  return ms >= 946'684'800'000 && ms < 4'102'444'800'000;
}

std::uint64_t ReadU64Le(const std::uint8_t* p) {
  std::uint64_t value = 0;
  for (int i = 7; i >= 0; --i) value = (value << 8) | p[i];
  return value;
}

bool StartsWith(const std::vector<std::uint8_t>& bytes, std::string_view prefix) {
  return bytes.size() >= prefix.size() &&
         std::equal(prefix.begin(), prefix.end(), bytes.begin(),
                    [](char a, std::uint8_t b) { return static_cast<std::uint8_t>(a) == b; });
}

// The chunk container: the first records' stamps are plausible and do not go backwards.
bool LooksLikeHostChunks(const std::vector<std::uint8_t>& head, std::uintmax_t file_size) {
  using io::kHostChunkRecordSize;
  if (file_size < kHostChunkRecordSize || file_size % kHostChunkRecordSize != 0) return false;
  std::uint64_t previous = 0;
  for (std::size_t offset = 0; offset + 8 <= head.size(); offset += kHostChunkRecordSize) {
    const std::uint64_t ms = ReadU64Le(head.data() + offset);
    if (!IsPlausibleEpochMs(ms) || ms < previous) return false;
    previous = ms;
  }
  return true;
}

bool ContainsTiMagic(const std::vector<std::uint8_t>& head) {
  const auto& magic = ti_mmwave::kMagicWord;
  return std::search(head.begin(), head.end(), magic.begin(), magic.end()) != head.end();
}

// candump -l lines start with "(<seconds>.<micro>) ".
bool LooksLikeCandump(const std::vector<std::uint8_t>& head) {
  if (head.empty() || head[0] != '(') return false;
  std::size_t i = 1;
  while (i < head.size() && std::isdigit(head[i])) ++i;
  return i > 1 && i < head.size() && head[i] == '.';
}

void CopyUartStats(const ti_mmwave::UartDecoderStats& stats, RadarLogSummary* summary) {
  summary->zero_object_frames = stats.zero_object_frames;
  summary->truncated_frames = stats.truncated_frames + stats.truncated_tail;
  summary->malformed_frames = stats.malformed_frames;
  summary->frame_number_gaps = stats.frame_number_gaps;
  summary->missing_frames = stats.missing_frames;
  summary->garbage_bytes = stats.garbage_bytes;
  summary->tlv_types_seen = stats.tlv_types_seen;
  summary->counters = {
      {"bytes", stats.bytes_fed},
      {"garbage_bytes", stats.garbage_bytes},
      {"resyncs", stats.resyncs},
      {"truncated_frames", stats.truncated_frames},
      {"truncated_tail", stats.truncated_tail},
      {"malformed_frames", stats.malformed_frames},
      {"bad_headers", stats.bad_headers},
      {"checksum_errors", stats.checksum_errors},
      {"dropped_bytes", stats.dropped_bytes},
      {"skipped_tlvs", stats.skipped_tlvs},
  };
}

// Decodes `bytes` with one framing and counts the frames, without delivering them.
std::uint64_t CountFrames(std::span<const std::uint8_t> bytes, ti_mmwave::UartFraming framing) {
  ti_mmwave::UartDecoderOptions options;
  options.framing = framing;
  std::uint64_t frames = 0;
  ti_mmwave::UartFrameDecoder decoder(options, [&frames](ti_mmwave::UartFrame&&) { ++frames; });
  decoder.Feed(bytes, Timestamp(0));
  decoder.Finish();
  return frames;
}

bool StopRequested(const RadarLogOptions& options) {
  return options.stop_requested != nullptr && options.stop_requested->load();
}

// Unwraps the 32-bit timeCpuCycles counter into seconds since the first frame.
class CycleCounterStamper {
 public:
  explicit CycleCounterStamper(double cycles_per_second) : cycles_per_second_(cycles_per_second) {}

  Timestamp Stamp(std::uint32_t cycles) {
    if (previous_) total_cycles_ += static_cast<std::uint32_t>(cycles - *previous_);
    previous_ = cycles;
    return Timestamp(std::llround(static_cast<double>(total_cycles_) / cycles_per_second_ * 1e9));
  }

 private:
  double cycles_per_second_;
  std::optional<std::uint32_t> previous_;
  std::uint64_t total_cycles_ = 0;
};

// Reads the first `size` bytes of a file (fewer when it is shorter).
Result<std::vector<std::uint8_t>> ReadHead(const std::filesystem::path& path, std::size_t size) {
  auto reader = io::ChunkedByteReader::Open(path, size);
  if (!reader.ok()) return reader.error();
  auto chunk = reader->Next();
  if (!chunk.ok()) return chunk.error();
  return std::vector<std::uint8_t>(chunk->begin(), chunk->end());
}

Result<RadarLogSummary> ReplayTiUart(const std::filesystem::path& path,
                                     const RadarLogOptions& options, const RadarFrameSink& sink) {
  // Which framing: the one that decodes more frames from the start of the capture.
  constexpr std::size_t kProbeBytes = 256 * 1024;
  auto probe = ReadHead(path, kProbeBytes);
  if (!probe.ok()) return probe.error();
  const bool people_counting = CountFrames(*probe, ti_mmwave::UartFraming::kPeopleCounting) >
                               CountFrames(*probe, ti_mmwave::UartFraming::kOutOfBoxDemo);

  ti_mmwave::UartDecoderOptions decoder_options;
  decoder_options.framing = people_counting ? ti_mmwave::UartFraming::kPeopleCounting
                                            : ti_mmwave::UartFraming::kOutOfBoxDemo;
  decoder_options.baud_rate = options.baud_rate;
  RadarLogSummary summary;
  summary.format = RadarLogFormat::kTiUart;
  summary.framing = people_counting ? "TI People Counting" : "TI out-of-box demo";
  CycleCounterStamper stamper(options.cpu_clock_hz);
  ti_mmwave::UartFrameDecoder decoder(decoder_options, [&](ti_mmwave::UartFrame&& frame) {
    if (!people_counting) frame.frame.stamp = stamper.Stamp(frame.time_cpu_cycles);
    sink(std::move(frame.frame));
  });
  // The capture is fed in pieces: the decoder is a stream decoder, and an hour of capture never
  // sits in memory. The host stamp passed with each piece is ignored (the stamper sets it).
  constexpr std::size_t kChunkBytes = 64 * 1024;
  auto reader = io::ChunkedByteReader::Open(path, kChunkBytes);
  if (!reader.ok()) return reader.error();
  while (!StopRequested(options)) {
    auto chunk = reader->Next();
    if (!chunk.ok()) return chunk.error();
    if (chunk->empty()) break;
    decoder.Feed(*chunk, Timestamp(0));
  }
  decoder.Finish();
  CopyUartStats(decoder.stats(), &summary);
  return summary;
}

Result<RadarLogSummary> ReplayTiChunks(const std::filesystem::path& path,
                                       const RadarLogOptions& options, const RadarFrameSink& sink) {
  auto reader = io::HostTimestampedChunkReader::Open(path);
  if (!reader.ok()) return reader.error();
  ti_mmwave::UartDecoderOptions decoder_options;
  decoder_options.baud_rate = options.baud_rate;
  decoder_options.refine_stamps = options.refine_host_stamps;
  RadarLogSummary summary;
  summary.format = RadarLogFormat::kTiChunks;
  summary.framing = "TI out-of-box demo";
  ti_mmwave::UartFrameDecoder decoder(
      decoder_options, [&](ti_mmwave::UartFrame&& frame) { sink(std::move(frame.frame)); });
  const Status replayed = ti_mmwave::ReplayHostTimestampedChunks(*reader, decoder);
  CopyUartStats(decoder.stats(), &summary);
  summary.counters["records"] = reader->records_read();
  // A damaged trailing record is damage, not a reason to lose the frames before it.
  if (!replayed.ok()) summary.counters["bad_trailing_record"] = 1;
  summary.bad_records = replayed.ok() ? 0 : 1;
  return summary;
}

Result<RadarLogSummary> ReplayCsv(const std::filesystem::path& path, const RadarLogOptions& options,
                                  const RadarFrameSink& sink) {
  auto reader = io::RadarCsvReader::Open(path);
  if (!reader.ok()) return reader.error();
  RadarLogSummary summary;
  summary.format = RadarLogFormat::kCsv;
  summary.framing = "radar detection CSV";
  while (!StopRequested(options)) {
    auto frame = reader->Next();
    if (!frame.ok()) {
      // A bad row is dropped and counted; the frames around it are still delivered.
      ++summary.bad_records;
      ++summary.counters["bad_lines"];
      if (summary.bad_records == 1) summary.first_bad_record = frame.error().message;
      continue;
    }
    if (!*frame) break;
    sink(std::move(**frame));
  }
  return summary;
}

Result<RadarLogSummary> ReplayRosbag(const std::filesystem::path& path,
                                     const RadarLogOptions& options, const RadarFrameSink& sink) {
  auto bag = rosbag::Bag::Open(path);
  if (!bag.ok()) return bag.error();
  std::string topic = options.rosbag_topic;
  if (topic.empty()) {
    std::vector<std::string> clouds;
    for (const rosbag::Connection& connection : bag->connections()) {
      if (connection.type == rosbag::kPointCloud2Type &&
          std::find(clouds.begin(), clouds.end(), connection.topic) == clouds.end()) {
        clouds.push_back(connection.topic);
      }
    }
    if (clouds.size() != 1) {
      std::string listed;
      for (const std::string& name : clouds) listed += (listed.empty() ? "" : ", ") + name;
      return Error{
          ErrorCode::kInvalidArgument,
          path.string() + ": " + std::to_string(clouds.size()) + " sensor_msgs/PointCloud2 topics" +
              (clouds.empty() ? "" : " (" + listed + ")") + ", name one with the topic option"};
    }
    topic = clouds.front();
  }
  // Scans stream chunk by chunk: an hour of bag never sits in memory.
  auto scans = rosbag::RadarScanReader::Open(*bag, topic);
  if (!scans.ok()) return scans.error();
  RadarLogSummary summary;
  summary.format = RadarLogFormat::kRosbag;
  summary.framing = "sensor_msgs/PointCloud2 on " + topic;
  std::uint64_t bad_messages = 0;
  std::uint64_t damaged = 0;
  while (!StopRequested(options)) {
    auto scan = scans->Next();
    if (!scan.ok()) {
      // A cloud that does not decode is dropped and counted; damage to the bag ends the replay
      // after the scans before it, counted as well.
      ++(scans->at_end() ? damaged : bad_messages);
      if (++summary.bad_records == 1) summary.first_bad_record = scan.error().message;
      continue;
    }
    if (!*scan) break;
    sink(std::move(**scan));
  }
  summary.counters = {{"bad_messages", bad_messages}, {"damaged_bag", damaged}};
  return summary;
}

Result<RadarLogSummary> ReplayCandump(const std::filesystem::path& path,
                                      const RadarLogOptions& options, const RadarFrameSink& sink) {
  auto reader = io::CandumpReader::Open(path);
  if (!reader.ok()) return reader.error();
  RadarLogSummary summary;
  summary.format = RadarLogFormat::kCandump;
  summary.framing = "TI CAN-FD scheme";
  can::TiCanRadarDecoder decoder(options.ti_can);
  const auto deliver = [&](std::optional<ti_mmwave::DecodedPacket> packet) {
    if (!packet) return;
    for (const std::uint32_t type : packet->tlv_types) summary.tlv_types_seen.insert(type);
    if (packet->frame.points.empty() && packet->header.num_detected_obj == 0) {
      ++summary.zero_object_frames;
    }
    sink(std::move(packet->frame));
  };
  std::uint64_t bad_lines = 0;
  while (!StopRequested(options)) {
    auto record = reader->Next();
    if (!record.ok()) {
      if (++bad_lines == 1) summary.first_bad_record = record.error().message;
      continue;
    }
    if (!*record) break;
    deliver(decoder.Push((*record)->frame, (*record)->stamp));
  }
  deliver(decoder.Finish());
  const can::TiCanRadarDecoderStats stats = decoder.stats();
  const can::TiCanReassemblerStats& reassembly = stats.reassembly;
  summary.truncated_frames = reassembly.truncated_packets + reassembly.interrupted_packets;
  summary.malformed_frames = reassembly.bad_headers + reassembly.sequence_errors +
                             reassembly.inconsistent_tlvs + stats.decode_errors;
  summary.frame_number_gaps = stats.frame_number_gaps;
  summary.bad_records = bad_lines;
  summary.counters = {
      {"can_frames", reassembly.frames},
      {"bad_lines", bad_lines},
      {"comment_lines", reader->comment_lines()},
      {"foreign_frames", reassembly.foreign_frames},
      {"other_sensor_frames", reassembly.other_sensor_frames},
      {"duplicate_frames", reassembly.duplicate_frames},
      {"orphan_frames", reassembly.orphan_frames},
      {"bad_headers", reassembly.bad_headers},
      {"sequence_errors", reassembly.sequence_errors},
      {"inconsistent_tlvs", reassembly.inconsistent_tlvs},
      {"interrupted_packets", reassembly.interrupted_packets},
      {"truncated_packets", reassembly.truncated_packets},
      {"decode_errors", stats.decode_errors},
  };
  return summary;
}

Result<RadarLogSummary> ReplayFormat(const std::filesystem::path& path, RadarLogFormat format,
                                     const RadarLogOptions& options, const RadarFrameSink& sink) {
  switch (format) {
    case RadarLogFormat::kCsv:
      return ReplayCsv(path, options, sink);
    case RadarLogFormat::kTiUart:
      return ReplayTiUart(path, options, sink);
    case RadarLogFormat::kTiChunks:
      return ReplayTiChunks(path, options, sink);
    case RadarLogFormat::kRosbag:
      return ReplayRosbag(path, options, sink);
    case RadarLogFormat::kCandump:
      return ReplayCandump(path, options, sink);
    case RadarLogFormat::kAuto:
      break;
  }
  assert(false && "ReplayFormat needs a concrete format");
  return Error{ErrorCode::kInvalidArgument, "no radar log format given"};
}

}  // namespace

const char* ToString(RadarLogFormat format) {
  for (const auto& [value, name] : kFormatNames) {
    if (value == format) return name;
  }
  return "unknown";
}

std::optional<RadarLogFormat> RadarLogFormatFromString(std::string_view name) {
  for (const auto& [value, format_name] : kFormatNames) {
    if (name == format_name) return value;
  }
  return std::nullopt;
}

bool RadarLogOptions::IsValid(std::string* error) const {
  std::string problems;
  if (!(cpu_clock_hz > 0 && std::isfinite(cpu_clock_hz))) problems += "cpu_clock_hz must be > 0; ";
  if (baud_rate == 0) problems += "baud_rate must be > 0; ";
  if (!(speed > 0 && std::isfinite(speed))) problems += "speed must be > 0; ";
  if (std::string why; !ti_can.IsValid(&why)) problems += "ti_can: " + why + "; ";
  if (error != nullptr) *error = problems.empty() ? "" : problems.substr(0, problems.size() - 2);
  return problems.empty();
}

Result<RadarLogFormat> DetectRadarLogFormat(const std::filesystem::path& path) {
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (ec) {
    return Error{std::filesystem::exists(path) ? ErrorCode::kIoError : ErrorCode::kNotFound,
                 path.string() + ": " + ec.message()};
  }
  std::ifstream in(path, std::ios::binary);
  std::vector<std::uint8_t> head(std::min<std::uintmax_t>(size, 64 * 1024));
  if (!in.read(reinterpret_cast<char*>(head.data()), static_cast<std::streamsize>(head.size()))) {
    return Error{ErrorCode::kIoError, path.string() + ": cannot read"};
  }
  if (StartsWith(head, "#ROSBAG V2.0\n")) return RadarLogFormat::kRosbag;
  if (StartsWith(head, io::kRadarCsvHeader)) return RadarLogFormat::kCsv;
  if (LooksLikeCandump(head)) return RadarLogFormat::kCandump;
  if (LooksLikeHostChunks(head, size)) return RadarLogFormat::kTiChunks;
  if (ContainsTiMagic(head)) return RadarLogFormat::kTiUart;
  return Error{ErrorCode::kParseError,
               path.string() +
                   ": unknown radar log format (expected a radar CSV, a TI UART capture, a "
                   "host-timestamped chunk container, a candump log or a ROS1 bag)"};
}

Result<RadarLogSummary> ReplayRadarLog(const std::filesystem::path& path,
                                       const RadarLogOptions& options, const RadarFrameSink& sink) {
  if (std::string why; !options.IsValid(&why)) return Error{ErrorCode::kInvalidArgument, why};
  RadarLogFormat format = options.format;
  if (format == RadarLogFormat::kAuto) {
    auto detected = DetectRadarLogFormat(path);
    if (!detected.ok()) return detected.error();
    format = *detected;
  }
  // Frame and point counts are kept here, the same way for every format.
  std::uint64_t frames = 0;
  std::uint64_t points = 0;
  std::uint64_t frames_without_points = 0;
  platform::SteadyClock steady_clock;
  std::optional<platform::ReplayPacer> pacer;
  if (options.pace == ReplayPace::kRecorded) {
    pacer.emplace(options.speed, options.clock != nullptr ? options.clock : &steady_clock);
  }
  const RadarFrameSink counting_sink = [&](RadarFrame&& frame) {
    if (pacer) pacer->WaitUntilDue(frame.stamp);
    ++frames;
    points += frame.points.size();
    frames_without_points += frame.points.empty() ? 1 : 0;
    sink(std::move(frame));
  };
  Result<RadarLogSummary> summary = ReplayFormat(path, format, options, counting_sink);
  if (summary.ok()) {
    summary->frames = frames;
    summary->points = points;
    summary->frames_without_points = frames_without_points;
  }
  return summary;
}

Result<RadarLog> ReadRadarLog(const std::filesystem::path& path, const RadarLogOptions& options) {
  RadarLog log;
  auto summary =
      ReplayRadarLog(path, options, [&log](RadarFrame&& frame) { log.frames.push_back(frame); });
  if (!summary.ok()) return summary.error();
  log.summary = std::move(*summary);
  return log;
}

}  // namespace radcal::replay
