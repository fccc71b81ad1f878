// VideoCaptureGrabber: frames from a V4L2 device, a GStreamer pipeline or a video file through
// OpenCV's VideoCapture.
//
// The three kinds differ in how they are opened, what their stamps mean and what the end of the
// stream means:
//   kV4l2Device  `target` is a device node (/dev/video0, a udev symlink under /dev/v4l/by-id/) or
//                an index N, meaning /dev/videoN; opened with CAP_V4L2. Stamp: the kernel's buffer
//                timestamp (CAP_PROP_POS_MSEC; uvcvideo and every current driver stamp on
//                CLOCK_MONOTONIC), accepted as kDriver when it lies between
//                `max_driver_stamp_latency` before and 1 ms after the host's grab time (a driver
//                that stamps on another clock fails this, and its frames fall back to the host
//                stamp). A failed grab is a lost device: the path is gone (unplugged) or the
//                driver failed; either way the capture reopens it with backoff.
//   kGStreamer   `target` is a pipeline ending in an appsink, e.g.
//                "v4l2src device=/dev/video0 ! videoconvert ! appsink"; opened with CAP_GSTREAMER.
//                Stamp: host monotonic at grab (OpenCV reports buffer times on the pipeline's
//                running-time clock, which is not the host clock). The end of the stream is a loss
//                (a live pipeline ends when its device fails) unless `pipeline_end_is_loss` is off
//                for a finite pipeline.
//   kVideoFile   `target` is a file path; opened with CAP_ANY (FFmpeg for the usual containers).
//                Stamp: `file_start` plus the frame's presentation time (CAP_PROP_POS_MSEC), as
//                kDriver. The end of the file is the end of the stream. A file that does not exist
//                (yet) is kNotFound, so the capture waits for it with backoff.
// Grab and decode are separate (grab(), then retrieve()) so that the host stamp is read the moment
// the frame was taken, before the decoding time of an MJPEG frame is added to it.
#pragma once

#include <memory>
#include <string>

#include "radcal/camera_capture/frame_grabber.hpp"
#include "radcal/camera_capture/video_backend.hpp"

namespace radcal::camera_capture {

enum class VideoSourceKind { kV4l2Device, kGStreamer, kVideoFile };

/// "v4l2", "gstreamer", "video-file".
const char* ToString(VideoSourceKind kind);

struct VideoCaptureGrabberOptions {
  VideoSourceKind kind = VideoSourceKind::kV4l2Device;
  /// Device node or index, pipeline, or file path (see the header comment).
  std::string target;
  /// kVideoFile: the stamp of presentation time 0.
  Timestamp file_start;
  /// kV4l2Device: the oldest driver stamp accepted, relative to the host's grab time. A driver
  /// stamp is taken when the last byte of the frame arrived; a frame that waited longer than this
  /// in the driver's queue is either stale or stamped on another clock.
  Duration max_driver_stamp_latency = std::chrono::seconds(1);
  /// kGStreamer: treat the end of the stream as a lost source (reopen) rather than the end.
  bool pipeline_end_is_loss = true;

  /// False, with every violated condition in *error (if not null).
  bool IsValid(std::string* error) const;
};

class VideoCaptureGrabber final : public FrameGrabber {
 public:
  /// options must be valid (asserted); the backend is opened by Open(), not here.
  VideoCaptureGrabber(VideoCaptureGrabberOptions options, std::unique_ptr<VideoBackend> backend,
                      HostClock clock);

  std::string Describe() const override;
  bool stamps_on_host_clock() const override;
  Status Open() override;
  void Close() override;
  GrabOutcome Grab() override;

  /// The path or pipeline handed to the backend (an index N becomes /dev/videoN).
  const std::string& resolved_target() const { return resolved_target_; }
  /// V4L2 frames whose driver stamp was rejected as implausible (host stamp used instead).
  std::uint64_t rejected_driver_stamps() const { return rejected_driver_stamps_; }

 private:
  GrabOutcome GrabFailed() const;
  void StampFrame(Timestamp host_after_grab, GrabOutcome& outcome);

  VideoCaptureGrabberOptions options_;
  std::unique_ptr<VideoBackend> backend_;
  HostClock clock_;
  std::string resolved_target_;
  bool open_ = false;
  std::uint64_t rejected_driver_stamps_ = 0;
};

/// A grabber on the real cv::VideoCapture, stamping with radcal::platform::MonotonicNow.
std::unique_ptr<FrameGrabber> MakeVideoCaptureGrabber(VideoCaptureGrabberOptions options);

}  // namespace radcal::camera_capture
