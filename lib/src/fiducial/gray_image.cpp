#include "gray_image.hpp"

#include <opencv2/imgproc.hpp>

namespace radcal::fiducial::detail {

bool ToGrayImage(const cv::Mat& image, const camera::CameraModel& camera, cv::Mat* gray,
                 std::string* message) {
  if (image.empty() || image.dims != 2) {
    *message = "the image is empty";
    return false;
  }
  if (image.depth() != CV_8U) {
    *message = "the image has depth " + std::to_string(image.depth()) +
               " (OpenCV code), 8-bit unsigned (CV_8U) expected";
    return false;
  }
  if (image.cols != camera.width_px || image.rows != camera.height_px) {
    *message = "the image is " + std::to_string(image.cols) + " x " + std::to_string(image.rows) +
               " px, the camera model is " + std::to_string(camera.width_px) + " x " +
               std::to_string(camera.height_px) + " px";
    return false;
  }
  switch (image.channels()) {
    case 1:
      *gray = image;
      return true;
    case 3:
      cv::cvtColor(image, *gray, cv::COLOR_BGR2GRAY);
      return true;
    case 4:
      cv::cvtColor(image, *gray, cv::COLOR_BGRA2GRAY);
      return true;
    default:
      *message = "the image has " + std::to_string(image.channels()) +
                 " channels, 1 (gray), 3 (BGR) or 4 (BGRA) expected";
      return false;
  }
}

}  // namespace radcal::fiducial::detail
