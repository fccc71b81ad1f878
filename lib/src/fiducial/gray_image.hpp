// GrayImage: the 8-bit gray view of a camera frame that the fiducial detectors work on.
//
// Frames arrive from drivers and files, so anything may come in: an empty matrix, a float image, a
// frame of another camera. The check happens once, here, and says precisely what is wrong, so that
// a detector never sees an image it could crash on.
#pragma once

#include <opencv2/core.hpp>
#include <string>

#include "radcal/camera/camera_model.hpp"

namespace radcal::fiducial::detail {

/// `image` as CV_8UC1 (a shared header for gray input, a converted copy for BGR / BGRA); false and
/// *message if it is empty, of another depth or channel count, or not the camera model's size.
bool ToGrayImage(const cv::Mat& image, const camera::CameraModel& camera, cv::Mat* gray,
                 std::string* message);

}  // namespace radcal::fiducial::detail
