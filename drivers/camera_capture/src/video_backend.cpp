#include "radcal/camera_capture/video_backend.hpp"

#include <opencv2/videoio.hpp>

namespace radcal::camera_capture {
namespace {

class OpenCvVideoBackend final : public VideoBackend {
 public:
  bool Open(const std::string& target, int api_preference) override {
    return capture_.open(target, api_preference);
  }
  void Release() override { capture_.release(); }
  bool Grab() override { return capture_.grab(); }
  bool Retrieve(cv::Mat& image) override { return capture_.retrieve(image); }
  double Get(int property) const override { return capture_.get(property); }

 private:
  cv::VideoCapture capture_;
};

}  // namespace

std::unique_ptr<VideoBackend> MakeOpenCvVideoBackend() {
  return std::make_unique<OpenCvVideoBackend>();
}

}  // namespace radcal::camera_capture
