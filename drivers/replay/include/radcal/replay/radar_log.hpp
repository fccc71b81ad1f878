// RadarLog: every recorded radar format replayed as one stream of radcal::RadarFrame.
//
// A user or a test hands over a file; the replay finds its format (or is told it), runs the same
// decoder the live driver runs, and delivers frames in file order through a callback. Every format
// is read as a stream (a bag one chunk at a time, in receive-time order), so hours of recording
// never sit in memory. The formats:
//   csv        radar detection CSV (lib/include/radcal/io/radar_csv.hpp)
//   ti-uart    raw UART bytes of a TI mmWave device, out-of-box demo framing (SDK 1.x-3.x) or the
//              3-D People Counting framing, told apart by which decodes the start of the file
//   ti-chunks  the host-timestamped chunk container ([u64 ms][1024 bytes] records)
//   candump    a candump -l log of the TI CAN / CAN-FD scheme
//   rosbag     a ROS1 bag with sensor_msgs/PointCloud2 radar scans on one topic
//
// Time: ti-chunks, candump and rosbag carry host or sensor stamps and keep them (ti-chunks refined
// by the radar's cycle counter unless switched off). A raw UART capture
// has no host time at all; its out-of-box frames are stamped from the radar's own timeCpuCycles
// counter (unwrapped, at `cpu_clock_hz`, the first frame at 0 s), which keeps the true frame
// spacing; People Counting frames carry no counter and are stamped by their byte offset at the line
// rate, which is only an ordering. Use a recorder with host stamps for anything that must meet a
// camera on a common clock.
#pragma once

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "radcal/can/ti_can_options.hpp"
#include "radcal/core/radar_frame.hpp"
#include "radcal/core/result.hpp"
#include "radcal/platform/clock.hpp"
#include "radcal/platform/replay_pacer.hpp"

namespace radcal::replay {

enum class RadarLogFormat { kAuto, kCsv, kTiUart, kTiChunks, kCandump, kRosbag };

const char* ToString(RadarLogFormat format);
/// "auto", "csv", "ti-uart", "ti-chunks", "candump", "rosbag".
std::optional<RadarLogFormat> RadarLogFormatFromString(std::string_view name);

/// Looks at the start of the file. Errors: kNotFound / kIoError, kParseError when no format fits.
Result<RadarLogFormat> DetectRadarLogFormat(const std::filesystem::path& path);

/// How fast a replay delivers frames: at once, or each when its stamp is due (ReplayPacer).
using platform::ReplayPace;

struct RadarLogOptions {
  RadarLogFormat format = RadarLogFormat::kAuto;
  ReplayPace pace = ReplayPace::kAsFastAsPossible;
  /// kRecorded: playback speed, 2 = twice as fast as recorded.
  double speed = 1.0;
  /// kRecorded: the clock that paces the frames (it must outlive the replay); null is the
  /// platform::SteadyClock.
  platform::Clock* clock = nullptr;
  /// rosbag: the PointCloud2 topic; empty picks the only PointCloud2 topic of the bag.
  std::string rosbag_topic;
  /// ti-uart: rate of the radar's timeCpuCycles counter (R4F of xwr16xx/18xx/68xx: 200 MHz).
  double cpu_clock_hz = 200e6;
  /// ti-uart / ti-chunks: serial line rate, to place frames that start inside a read.
  std::uint32_t baud_rate = 921600;
  /// ti-chunks: refine the host stamps with the radar's cycle counter (ti_mmwave CpuCycleClock),
  /// which removes the recorder's read latency and millisecond quantisation.
  bool refine_host_stamps = true;
  /// candump: the CAN IDs of the TI scheme and the sensor offset.
  can::TiCanOptions ti_can;
  /// When set, the replay checks it between frames (csv, candump, rosbag) or reads (ti-uart) and
  /// ends early, with the summary of what it delivered, once it is true: a daemon's shutdown does
  /// not wait for the rest of an hour of log.
  const std::atomic<bool>* stop_requested = nullptr;

  bool IsValid(std::string* error) const;
};

/// What a replay saw, for the user's summary and for tests.
struct RadarLogSummary {
  RadarLogFormat format = RadarLogFormat::kAuto;
  std::string framing;       // e.g. "TI out-of-box demo", "TI People Counting", "TI CAN-FD"
  std::uint64_t frames = 0;  // delivered
  std::uint64_t points = 0;  // in delivered frames
  std::uint64_t frames_without_points = 0;
  std::uint64_t zero_object_frames = 0;  // TI: a point TLV of length 0 (firmware quirk)
  std::uint64_t truncated_frames = 0;    // cut by data loss, never delivered
  std::uint64_t malformed_frames = 0;    // complete but inconsistent, never delivered
  std::uint64_t frame_number_gaps = 0;
  std::uint64_t missing_frames = 0;
  std::uint64_t garbage_bytes = 0;
  std::uint64_t bad_records = 0;  // csv rows / candump lines / bag messages that could not be read
  /// The message of the first bad record ("file:line: expected ..."), empty when there was none.
  std::string first_bad_record;
  std::set<std::uint32_t> tlv_types_seen;
  /// Error counters by name, for everything above and format-specific ones.
  std::map<std::string, std::uint64_t> counters;
};

using RadarFrameSink = std::function<void(RadarFrame&&)>;

/// Replays `path` and calls `sink` for every frame, in file order. Frames already delivered stay
/// delivered when a later part of the file turns out to be damaged: damage is counted in the
/// summary; only an unreadable file or an unusable format is an error.
Result<RadarLogSummary> ReplayRadarLog(const std::filesystem::path& path,
                                       const RadarLogOptions& options, const RadarFrameSink& sink);

/// ReplayRadarLog into a vector.
struct RadarLog {
  std::vector<RadarFrame> frames;
  RadarLogSummary summary;
};
Result<RadarLog> ReadRadarLog(const std::filesystem::path& path, const RadarLogOptions& options);

}  // namespace radcal::replay
