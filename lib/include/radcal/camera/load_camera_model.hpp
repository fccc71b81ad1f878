// LoadCameraModel: intrinsics from the two calibration files users actually have.
//
// OpenCV calibration YAML is what OpenCV's calibration sample (samples/cpp/calibration.cpp) and
// its tutorial program write through cv::FileStorage:
//   image_width: 752
//   image_height: 480
//   camera_matrix: !!opencv-matrix {rows: 3, cols: 3, dt: d, data: [fx, 0, cx, 0, fy, cy, 0, 0, 1]}
//   distortion_coefficients: !!opencv-matrix {rows: 5, cols: 1, dt: d, data: [k1, k2, p1, p2, k3]}
// with 4 or 5 radial-tangential coefficients. A fisheye calibration is marked by
// `distortion_model: fisheye` (or the tutorial's `fisheye_model: 1`) and has 4 equidistant ones;
// `distortion_model: plumb_bob | radtan` is accepted for the default model. The file is read with
// cv::FileStorage, so every YAML or JSON form it accepts works.
//
// Kalibr camchain YAML (kalibr_calibrate_cameras, camchain-imucam) lists cameras cam0, cam1, ...:
//   cam0:
//     camera_model: pinhole
//     intrinsics: [fu, fv, pu, pv]
//     distortion_model: radtan | equidistant | none
//     distortion_coeffs: [k1, k2, p1, p2] | [k1, k2, k3, k4] | []
//     resolution: [width, height]
// Kalibr's other projection models (omni, ds, eucm) and its fov distortion are not pinhole +
// radtan/equidistant and are rejected as unsupported rather than approximated.
//
// The format is detected from the content, not the file name: a top-level camera_matrix means
// OpenCV, a top-level `kalibr_camera` map (cam0 by default) means Kalibr. Every failure is a
// Result error whose message names the file and the offending key.
#pragma once

#include <filesystem>
#include <string_view>

#include "radcal/camera/camera_model.hpp"
#include "radcal/core/result.hpp"

namespace radcal::camera {

/// The camera model of an OpenCV calibration file or of camera `kalibr_camera` in a Kalibr
/// camchain. Errors: kNotFound (no file, no such camera), kParseError (malformed YAML, missing key,
/// wrong value count), kInvalidArgument (non-positive size or focal length), kUnsupported (a
/// camera or distortion model other than pinhole with none/radtan/equidistant).
Result<CameraModel> LoadCameraModel(const std::filesystem::path& path,
                                    std::string_view kalibr_camera = "cam0");

}  // namespace radcal::camera
