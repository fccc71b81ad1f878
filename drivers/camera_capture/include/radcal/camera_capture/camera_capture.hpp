// CameraCapture: a camera source read on its own thread, surviving loss, damage and stalls, with
// the freshest frames waiting in a bounded queue.
//
// The capture thread runs one loop for every FrameGrabber:
//   closed     Open(). Success resets the backoff (and counts a reconnect after a loss). Failure is
//              counted, logged once per outage (later attempts at debug level), and the next
//              attempt waits `initial_backoff`, growing by `backoff_factor` up to `max_backoff`,
//              exactly like radcal::serial::SerialByteSource. A source that is absent at start is
//              waited for like one that vanished.
//   open       Grab(). A frame is normalised to 8 bits (BGRA becomes BGR; with `gray` everything
//              becomes CV_8UC1), judged for lateness, numbered and queued. A corrupt, missing or
//              malformed entry is counted, logged and skipped. A lost source is closed, counted as
//              a disconnect and reopened with backoff, the first attempt `initial_backoff` later
//              (the node of an unplugged device lingers for a moment). The end of a recording
//              closes the queue: the consumer drains it and then sees kEndOfStream.
// Late frames are dropped before the queue, never delivered: a stamp that is not after the
// previous queued stamp (time must advance for the spline, and a repeated stamp is a duplicate),
// or, for sources stamped on the host clock, a frame already older than `max_frame_age` when it was
// grabbed (a camera that buffered frames while the host was busy).
//
// Counters (stats(), from any thread) satisfy grabbed = late + queued, queued = delivered + dropped
// + frames still in the queue. Damage is logged with its detail: every occurrence up to
// `log_first_n_problems` of each kind, then every `log_every_nth_problem`-th, so a source that
// breaks for good cannot flood the log.
//
// Consumer: Next(timeout) returns a frame, or kStalled when none came within the timeout. A stall
// is counted and logged once per episode (with whether the source is connected at all), and its end
// is logged with its length, so a frozen camera is visible in the log and in the counters while
// the consumer goes on waiting. Next() is for one consumer thread.
//
// Stopping: RequestStop() or the destructor ends the thread. A Grab() that is blocked in the
// backend finishes first (a V4L2 read waits at most OpenCV's select timeout, 10 s by default);
// a backoff wait ends at once.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <stop_token>
#include <string>
#include <thread>

#include "radcal/camera_capture/frame_grabber.hpp"
#include "radcal/camera_capture/frame_queue.hpp"
#include "radcal/core/result.hpp"
#include "radcal/core/time.hpp"

namespace radcal::camera_capture {

struct CameraCaptureOptions {
  /// Frames held for the consumer; >= 1. A few frames absorb the consumer's jitter; more only
  /// add latency under kDropOldest.
  std::size_t queue_capacity = 4;
  /// kDropOldest for live sources, kWaitForRoom to process a recording without losing a frame.
  OverflowPolicy overflow = OverflowPolicy::kDropOldest;
  /// Reconnect backoff, as in SerialByteSourceOptions: initial > 0, max >= initial, factor >= 1.
  Duration initial_backoff = std::chrono::milliseconds(100);
  Duration max_backoff = std::chrono::seconds(5);
  double backoff_factor = 2.0;
  /// Host-clock sources: a frame older than this when grabbed is late; nullopt switches it off.
  std::optional<Duration> max_frame_age = std::chrono::seconds(1);
  /// Deliver CV_8UC1 for every source (visual odometry and the fiducial detectors want gray).
  bool gray = false;
  /// Damage logging: every one of the first n of each kind, then every nth-th; both >= 1.
  std::uint64_t log_first_n_problems = 10;
  std::uint64_t log_every_nth_problem = 100;
  /// Host clock for frame ages; radcal::platform::MonotonicNow when empty.
  HostClock clock;

  /// False, with every violated condition in *error (if not null).
  bool IsValid(std::string* error) const;
};

struct CameraCaptureStats {
  std::uint64_t grabbed = 0;        // frames the source produced
  std::uint64_t queued = 0;         // grabbed and not late
  std::uint64_t delivered = 0;      // handed to the consumer by Next()
  std::uint64_t dropped = 0;        // pushed out of the full queue (kDropOldest)
  std::uint64_t late = 0;           // stamp not after the previous, or older than max_frame_age
  std::uint64_t corrupt = 0;        // empty, undecodable or of an unsupported pixel type
  std::uint64_t missing = 0;        // listed image files that do not exist
  std::uint64_t malformed = 0;      // timestamp list entries that cannot be parsed
  std::uint64_t disconnects = 0;    // losses of an open source
  std::uint64_t reconnects = 0;     // successful opens after a disconnect
  std::uint64_t open_failures = 0;  // failed open attempts (start-up included)
  std::uint64_t stalls = 0;         // episodes in which Next() timed out
  bool connected = false;
  bool finished = false;  // the recording ended; nothing more will be queued
};

enum class NextResult {
  kFrame,        // *frame holds the next frame
  kStalled,      // no frame within the timeout (the source is stalled, lost or slow)
  kEndOfStream,  // the recording ended and every frame of it was delivered
  kStopped,      // RequestStop() was called
};

const char* ToString(NextResult result);

class CameraCapture {
 public:
  /// Validates the options and starts the capture thread, which opens the source.
  /// Errors: kInvalidArgument (options, with every reason).
  static Result<std::unique_ptr<CameraCapture>> Start(std::unique_ptr<FrameGrabber> grabber,
                                                      CameraCaptureOptions options);

  CameraCapture(const CameraCapture&) = delete;
  CameraCapture& operator=(const CameraCapture&) = delete;
  /// Stops and joins the thread.
  ~CameraCapture();

  /// Waits up to `timeout` (>= 0) for the next frame (see the header comment).
  NextResult Next(Duration timeout, CapturedFrame* frame);

  /// Ends the capture; Next() returns kStopped from now on. Thread-safe.
  void RequestStop();

  CameraCaptureStats stats() const;
  /// The source, for log lines and summaries.
  const std::string& description() const { return description_; }

 private:
  CameraCapture(std::unique_ptr<FrameGrabber> grabber, CameraCaptureOptions options);

  void Run(std::stop_token stop);
  bool OpenWithBackoff(const std::stop_token& stop);  // false when stopped
  void HandleFrame(GrabOutcome&& outcome);
  void CountProblem(GrabStatus status, const std::string& detail);
  bool ShouldLog(std::uint64_t count) const;
  bool WaitOrStop(const std::stop_token& stop, Duration delay);  // true when stopped

  std::unique_ptr<FrameGrabber> grabber_;
  CameraCaptureOptions options_;
  std::string description_;
  FrameQueue queue_;

  // Capture thread only.
  std::optional<Timestamp> last_queued_stamp_;
  std::uint64_t next_sequence_ = 0;
  Duration backoff_;
  bool ever_connected_ = false;
  bool outage_logged_ = false;  // one warning per outage, not one per failed attempt
  std::chrono::steady_clock::time_point outage_start_;
  std::uint64_t outage_attempts_ = 0;

  // Consumer thread only.
  bool stalled_ = false;
  std::chrono::steady_clock::time_point last_delivery_;  // or the start, before the first frame

  std::mutex wait_mutex_;
  std::condition_variable_any wait_cv_;  // backoff waits, woken by a stop request
  std::atomic<bool> stop_requested_{false};

  std::atomic<std::uint64_t> grabbed_{0};
  std::atomic<std::uint64_t> queued_{0};
  std::atomic<std::uint64_t> delivered_{0};
  std::atomic<std::uint64_t> late_{0};
  std::atomic<std::uint64_t> corrupt_{0};
  std::atomic<std::uint64_t> missing_{0};
  std::atomic<std::uint64_t> malformed_{0};
  std::atomic<std::uint64_t> disconnects_{0};
  std::atomic<std::uint64_t> reconnects_{0};
  std::atomic<std::uint64_t> open_failures_{0};
  std::atomic<std::uint64_t> stalls_{0};
  std::atomic<bool> connected_{false};
  std::atomic<bool> finished_{false};

  std::jthread thread_;  // last: started after every member above exists, joined first
};

}  // namespace radcal::camera_capture
