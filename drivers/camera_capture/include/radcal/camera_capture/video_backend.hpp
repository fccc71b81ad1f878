// VideoBackend: the five cv::VideoCapture calls that VideoCaptureGrabber makes, behind an
// interface.
//
// cv::VideoCapture talks to V4L2 devices, GStreamer and FFmpeg directly, so nothing between it and
// the hardware can be swapped in a test: a machine without a camera could never exercise the V4L2
// path, and no test could unplug a device. The grabber therefore owns a VideoBackend instead of a
// cv::VideoCapture. MakeOpenCvVideoBackend() forwards to cv::VideoCapture one to one; a test double
// plays a device that produces frames, fails, vanishes and comes back. The calls mirror
// cv::VideoCapture exactly (same arguments, same meaning of the return values), so the grabber's
// logic is the same against either.
#pragma once

#include <memory>
#include <opencv2/core/mat.hpp>
#include <string>

namespace radcal::camera_capture {

class VideoBackend {
 public:
  virtual ~VideoBackend() = default;

  /// cv::VideoCapture::open(target, api_preference): true when opened.
  virtual bool Open(const std::string& target, int api_preference) = 0;
  /// cv::VideoCapture::release().
  virtual void Release() = 0;
  /// cv::VideoCapture::grab(): true when a frame was taken (not yet decoded).
  virtual bool Grab() = 0;
  /// cv::VideoCapture::retrieve(image): decodes the grabbed frame; false or an empty image when
  /// it cannot.
  virtual bool Retrieve(cv::Mat& image) = 0;
  /// cv::VideoCapture::get(property): 0 when the backend does not know the property.
  virtual double Get(int property) const = 0;
};

/// The real thing: a cv::VideoCapture.
std::unique_ptr<VideoBackend> MakeOpenCvVideoBackend();

}  // namespace radcal::camera_capture
