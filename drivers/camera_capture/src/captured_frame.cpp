#include "radcal/camera_capture/captured_frame.hpp"

#include "radcal/camera_capture/frame_grabber.hpp"

namespace radcal::camera_capture {

const char* ToString(StampSource source) {
  switch (source) {
    case StampSource::kDriver:
      return "driver";
    case StampSource::kHostMonotonic:
      return "host-monotonic";
  }
  return "unknown";
}

const char* ToString(GrabStatus status) {
  switch (status) {
    case GrabStatus::kFrame:
      return "frame";
    case GrabStatus::kCorrupt:
      return "corrupt";
    case GrabStatus::kMissing:
      return "missing";
    case GrabStatus::kMalformed:
      return "malformed";
    case GrabStatus::kEndOfStream:
      return "end of stream";
    case GrabStatus::kLost:
      return "lost";
  }
  return "unknown";
}

}  // namespace radcal::camera_capture
