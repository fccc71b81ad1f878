// FrameGrabber: the seam between a camera source and the capture thread.
//
// Every source (a V4L2 device, a GStreamer pipeline, a video file, an EuRoC image folder, a test
// double) is one FrameGrabber: it opens, hands over one frame per Grab() and closes. It knows
// nothing of threads, queues, counters or reconnecting; CameraCapture does all of that the same
// way for every source. A Grab() says what happened, so that the capture thread can count it:
//   kFrame        an image with its stamp
//   kCorrupt      the source produced something that is not an image (empty or undecodable)
//   kMissing      a listed image file does not exist
//   kMalformed    a timestamp list entry cannot be parsed
//   kEndOfStream  a recording ended; no frame will ever follow
//   kLost         the device or file went away; the grabber must be closed and opened again
// Entries that are corrupt, missing or malformed are skipped: the next Grab() moves on.
#pragma once

#include <functional>
#include <string>

#include "radcal/camera_capture/captured_frame.hpp"
#include "radcal/core/result.hpp"
#include "radcal/core/time.hpp"

namespace radcal::camera_capture {

/// The host clock of live stamps; radcal::platform::MonotonicNow unless a test injects another.
using HostClock = std::function<Timestamp()>;

enum class GrabStatus { kFrame, kCorrupt, kMissing, kMalformed, kEndOfStream, kLost };

const char* ToString(GrabStatus status);

struct GrabOutcome {
  GrabStatus status = GrabStatus::kLost;
  /// kFrame: the image (any 8-bit type with 1, 3 or 4 channels; CameraCapture normalises it).
  cv::Mat image;
  /// kFrame: the frame's stamp and where it came from.
  Timestamp stamp;
  StampSource stamp_source = StampSource::kHostMonotonic;
  /// Every other status: what went wrong, naming the device, file or csv line.
  std::string detail;
};

class FrameGrabber {
 public:
  virtual ~FrameGrabber() = default;

  /// The source in one phrase for log lines, e.g. "V4L2 device /dev/video0".
  virtual std::string Describe() const = 0;

  /// True when the stamps are on the host's CLOCK_MONOTONIC (live sources), so their age can be
  /// judged against the host clock; false for recordings, whose stamps are on the recorder's clock.
  virtual bool stamps_on_host_clock() const = 0;

  /// Opens the source (again after Close()). Errors: kNotFound when the device, file or folder is
  /// absent (a reason to retry later), kIoError / kParseError when it exists but cannot be used.
  virtual Status Open() = 0;

  /// Releases the source; Open() may follow. Harmless when not open.
  virtual void Close() = 0;

  /// Takes the next frame; may block for as long as the source takes to produce one. Only after a
  /// successful Open() (asserted by implementations).
  virtual GrabOutcome Grab() = 0;
};

}  // namespace radcal::camera_capture
