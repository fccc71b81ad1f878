#include "radcal/camera_capture/video_capture_grabber.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <filesystem>
#include <opencv2/videoio.hpp>
#include <optional>
#include <system_error>
#include <utility>

#include "radcal/platform/clock.hpp"

namespace radcal::camera_capture {
namespace {

bool AllDigits(const std::string& text) {
  return !text.empty() &&
         std::all_of(text.begin(), text.end(), [](char c) { return c >= '0' && c <= '9'; });
}

bool PathExists(const std::string& path) {
  std::error_code ec;
  return std::filesystem::exists(path, ec);
}

/// A property in milliseconds as a duration; nullopt when not finite.
std::optional<Duration> Milliseconds(double ms) {
  if (!std::isfinite(ms)) return std::nullopt;
  return Duration(std::llround(ms * 1e6));
}

}  // namespace

const char* ToString(VideoSourceKind kind) {
  switch (kind) {
    case VideoSourceKind::kV4l2Device:
      return "v4l2";
    case VideoSourceKind::kGStreamer:
      return "gstreamer";
    case VideoSourceKind::kVideoFile:
      return "video-file";
  }
  return "unknown";
}

bool VideoCaptureGrabberOptions::IsValid(std::string* error) const {
  std::string reasons;
  const auto fail = [&reasons](const std::string& why) {
    if (!reasons.empty()) reasons += "; ";
    reasons += why;
  };
  if (target.empty()) fail("target is empty");
  if (max_driver_stamp_latency <= Duration(0)) fail("max_driver_stamp_latency must be > 0");
  if (error != nullptr) *error = reasons;
  return reasons.empty();
}

VideoCaptureGrabber::VideoCaptureGrabber(VideoCaptureGrabberOptions options,
                                         std::unique_ptr<VideoBackend> backend, HostClock clock)
    : options_(std::move(options)), backend_(std::move(backend)), clock_(std::move(clock)) {
  [[maybe_unused]] std::string why;
  assert(options_.IsValid(&why));
  assert(backend_ && clock_);
  resolved_target_ = options_.kind == VideoSourceKind::kV4l2Device && AllDigits(options_.target)
                         ? "/dev/video" + options_.target
                         : options_.target;
}

std::string VideoCaptureGrabber::Describe() const {
  switch (options_.kind) {
    case VideoSourceKind::kV4l2Device:
      return "V4L2 device " + resolved_target_;
    case VideoSourceKind::kGStreamer:
      return "GStreamer pipeline '" + resolved_target_ + "'";
    case VideoSourceKind::kVideoFile:
      return "video file " + resolved_target_;
  }
  return resolved_target_;
}

bool VideoCaptureGrabber::stamps_on_host_clock() const {
  return options_.kind != VideoSourceKind::kVideoFile;
}

Status VideoCaptureGrabber::Open() {
  Close();
  // A device node or file that is not there is worth waiting for; one that is there but refuses
  // to open (busy, wrong format, permission) is reported as such.
  const bool names_path = options_.kind != VideoSourceKind::kGStreamer;
  if (names_path && !PathExists(resolved_target_)) {
    return Error{ErrorCode::kNotFound, Describe() + ": no such file or device"};
  }
  const int api = options_.kind == VideoSourceKind::kV4l2Device  ? cv::CAP_V4L2
                  : options_.kind == VideoSourceKind::kGStreamer ? cv::CAP_GSTREAMER
                                                                 : cv::CAP_ANY;
  if (!backend_->Open(resolved_target_, api)) {
    backend_->Release();
    return Error{ErrorCode::kIoError, Describe() + ": OpenCV cannot open it"};
  }
  open_ = true;
  return Status::Ok();
}

void VideoCaptureGrabber::Close() {
  if (open_) backend_->Release();
  open_ = false;
}

GrabOutcome VideoCaptureGrabber::GrabFailed() const {
  GrabOutcome outcome;
  switch (options_.kind) {
    case VideoSourceKind::kV4l2Device:
      outcome.status = GrabStatus::kLost;
      outcome.detail = PathExists(resolved_target_) ? Describe() + ": grab failed"
                                                    : Describe() + ": device node is gone";
      break;
    case VideoSourceKind::kGStreamer:
      outcome.status = options_.pipeline_end_is_loss ? GrabStatus::kLost : GrabStatus::kEndOfStream;
      outcome.detail = Describe() + ": the pipeline ended";
      break;
    case VideoSourceKind::kVideoFile:
      outcome.status = GrabStatus::kEndOfStream;
      outcome.detail = Describe() + ": end of file";
      break;
  }
  return outcome;
}

void VideoCaptureGrabber::StampFrame(Timestamp host_after_grab, GrabOutcome& outcome) {
  outcome.stamp = host_after_grab;
  outcome.stamp_source = StampSource::kHostMonotonic;
  // A GStreamer position is on the pipeline's clock (and OpenCV warns on every query): not asked.
  if (options_.kind == VideoSourceKind::kGStreamer) return;
  const std::optional<Duration> position = Milliseconds(backend_->Get(cv::CAP_PROP_POS_MSEC));
  switch (options_.kind) {
    case VideoSourceKind::kV4l2Device: {
      // OpenCV reports 0 before the driver has stamped anything.
      if (!position || *position <= Duration(0)) return;
      const Timestamp driver(position->count());
      const Duration latency = host_after_grab - driver;
      // The ms value carries microseconds, so a driver stamp may exceed the host's by rounding
      // only; 1 ms of slack covers that and a host clock read a little early.
      if (latency < -Duration(std::chrono::milliseconds(1)) ||
          latency > options_.max_driver_stamp_latency) {
        ++rejected_driver_stamps_;
        return;
      }
      outcome.stamp = driver;
      outcome.stamp_source = StampSource::kDriver;
      return;
    }
    case VideoSourceKind::kGStreamer:
      break;
    case VideoSourceKind::kVideoFile:
      outcome.stamp = options_.file_start + position.value_or(Duration(0));
      outcome.stamp_source = StampSource::kDriver;
      return;
  }
}

GrabOutcome VideoCaptureGrabber::Grab() {
  assert(open_);
  if (!backend_->Grab()) return GrabFailed();
  const Timestamp host_after_grab = clock_();
  GrabOutcome outcome;
  if (!backend_->Retrieve(outcome.image) || outcome.image.empty()) {
    outcome.status = GrabStatus::kCorrupt;
    outcome.detail = Describe() + ": frame could not be decoded";
    outcome.image.release();
    return outcome;
  }
  // The backend may reuse its buffer for the next frame; the frame must own its pixels.
  outcome.image = outcome.image.clone();
  outcome.status = GrabStatus::kFrame;
  StampFrame(host_after_grab, outcome);
  return outcome;
}

std::unique_ptr<FrameGrabber> MakeVideoCaptureGrabber(VideoCaptureGrabberOptions options) {
  return std::make_unique<VideoCaptureGrabber>(std::move(options), MakeOpenCvVideoBackend(),
                                               platform::MonotonicNow);
}

}  // namespace radcal::camera_capture
