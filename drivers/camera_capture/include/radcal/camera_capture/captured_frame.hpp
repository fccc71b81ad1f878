// CapturedFrame: one camera image with the instant it was taken, on the radar's clock domain.
//
// The calibration compares camera egomotion with radar ego-velocity over time, so a frame's stamp
// must live on the same clock as the radar frames it is compared with. A live radar frame is
// stamped with host CLOCK_MONOTONIC at arrival (radcal::platform::MonotonicNow, optionally refined
// from the sensor's cycle counter); live camera frames use the same clock, so the two meet without
// any further mapping:
//   kDriver         the source's own stamp. For a V4L2 device that is the kernel's buffer
//                   timestamp (taken when the frame finished arriving, on CLOCK_MONOTONIC, free of
//                   the host's scheduling delay); for a recording it is the recording's stamp (a
//                   EuRoC csv entry, a video file's position added to a configured start), which is
//                   on whatever clock the recorder used.
//   kHostMonotonic  host CLOCK_MONOTONIC read right after the grab returned, before decoding; late
//                   by the transport's latency and the scheduler, used when the source has no
//                   stamp of its own (a GStreamer pipeline, a V4L2 driver whose stamp is
//                   implausible).
// The remaining offset between the camera's exposure and either stamp is the time offset `tau`
// that the calibration estimates.
//
// The image is 8-bit: CV_8UC1 for a monochrome source (or when gray output is requested), else
// CV_8UC3 in OpenCV's BGR channel order. Each frame owns its pixels (no buffer is shared with the
// capture backend), so a consumer may keep it as long as it wants.
#pragma once

#include <cstdint>
#include <opencv2/core/mat.hpp>

#include "radcal/core/time.hpp"

namespace radcal::camera_capture {

enum class StampSource {
  kDriver,         // the source's own stamp (see above)
  kHostMonotonic,  // host CLOCK_MONOTONIC right after the grab
};

/// "driver" or "host-monotonic".
const char* ToString(StampSource source);

struct CapturedFrame {
  /// When the frame was taken, on the radar's clock domain (see the header comment).
  Timestamp stamp;
  StampSource stamp_source = StampSource::kHostMonotonic;
  /// 0, 1, 2, ... for every frame that entered the queue; a gap means the queue dropped frames.
  std::uint64_t sequence = 0;
  /// CV_8UC1 or CV_8UC3 (BGR), never empty.
  cv::Mat image;
};

}  // namespace radcal::camera_capture
