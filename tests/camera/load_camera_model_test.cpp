#include "radcal/camera/load_camera_model.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "../support/temp_folder.hpp"

namespace radcal::camera {
namespace {

using radcal::testing::TempFolder;

// The shape of the file that OpenCV's samples/cpp/calibration.cpp writes (saveCameraParams),
// including its "%YAML:1.0" directive and the per-view matrices a loader has to skip.
constexpr const char* kOpenCvSample = R"(%YAML:1.0
---
calibration_time: "Mon 13 Nov 2023 10:12:45 CET"
nframes: 24
image_width: 640
image_height: 480
board_width: 9
board_height: 6
square_size: 2.5000000372529030e-02
flags: 0
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 5.3591573396163199e+02, 0., 3.4228315473308373e+02, 0.,
       5.3591573396163199e+02, 2.3557082909788173e+02, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 5
   cols: 1
   dt: d
   data: [ -2.6637260909660682e-01, -3.8588898922304653e-02,
       1.7831947042852964e-03, -2.8122100441115472e-04,
       2.3839153080878486e-01 ]
avg_reprojection_error: 3.9267538699060092e-01
per_view_reprojection_errors: !!opencv-matrix
   rows: 2
   cols: 1
   dt: f
   data: [ 1.92965463e-01, 1.18204820e+00 ]
extrinsic_parameters: !!opencv-matrix
   rows: 2
   cols: 6
   dt: d
   data: [ 1.6, 0.2, -0.3, -2.9, 2.3, 1.2e+01, 1.7, 0.3, -0.4, -3.1, 2.7, 1.0e+01 ]
)";

// EuRoC MAV V1_01 cam0 and cam1 as Kalibr writes a camchain.
constexpr const char* kKalibrEuroc = R"(cam0:
  T_cam_imu:
  - [0.0148655429818, -0.999880929698, 0.00414029679422, -0.0216401454975]
  - [0.999557249008, 0.0149672133247, 0.025715529948, -0.064676986768]
  - [-0.0257744366974, 0.00375618835797, 0.999660727178, 0.00981073058949]
  - [0.0, 0.0, 0.0, 1.0]
  cam_overlaps: [1]
  camera_model: pinhole
  distortion_coeffs: [-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05]
  distortion_model: radtan
  intrinsics: [458.654, 457.296, 367.215, 248.375]
  resolution: [752, 480]
  rostopic: /cam0/image_raw
cam1:
  T_cam_imu:
  - [0.0125552670891, -0.999755099723, 0.0182237714554, -0.0198435579556]
  - [0.999598781151, 0.0130119051815, 0.0251588363115, 0.0453689425024]
  - [-0.0253898008918, 0.0179005838253, 0.999517347078, 0.00786212447038]
  - [0.0, 0.0, 0.0, 1.0]
  T_cn_cnm1:
  - [0.999997256477797, -0.002317135723275, -0.000343393120620, 0.110074137800478]
  - [0.002312067192432, 0.999898048507103, -0.014090668452683, -0.000156612054392]
  - [0.000376008102320, 0.014089835846691, 0.999900662638081, 0.000889382785432]
  - [0.0, 0.0, 0.0, 1.0]
  cam_overlaps: [0]
  camera_model: pinhole
  distortion_coeffs: [-0.28368365, 0.07451284, -0.00010473, -3.55590700e-05]
  distortion_model: radtan
  intrinsics: [457.587, 456.134, 379.999, 255.238]
  resolution: [752, 480]
  rostopic: /cam1/image_raw
)";

// TUM VI cam0 (512 x 512 equidistant).
constexpr const char* kKalibrTumVi = R"(cam0:
  camera_model: pinhole
  distortion_coeffs: [0.0034823894022493434, 0.0007150348452162257, -0.0020532361418706202,
    0.00020293673591811182]
  distortion_model: equidistant
  intrinsics: [190.97847715128717, 190.9733070521226, 254.93170605935475, 256.8974428996504]
  resolution: [512, 512]
  rostopic: /cam0/image_raw
)";

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

class LoadCameraModelTest : public ::testing::Test {
 protected:
  std::filesystem::path Write(const std::string& name, const std::string& text) {
    const std::filesystem::path path = folder_.path() / name;
    std::ofstream(path, std::ios::binary) << text;
    return path;
  }

  // Loads `text` and expects an error with `code` whose message contains `fragment`.
  void ExpectError(const std::string& text, ErrorCode code, const std::string& fragment,
                   std::string_view camera = "cam0") {
    const Result<CameraModel> model = LoadCameraModel(Write("bad.yaml", text), camera);
    ASSERT_FALSE(model.ok());
    EXPECT_EQ(model.error().code, code) << model.error().message;
    EXPECT_NE(model.error().message.find(fragment), std::string::npos) << model.error().message;
    EXPECT_NE(model.error().message.find("bad.yaml"), std::string::npos) << model.error().message;
  }

  TempFolder folder_;
};

TEST_F(LoadCameraModelTest, ReadsTheOpenCvCalibrationSampleOutput) {
  const Result<CameraModel> model = LoadCameraModel(Write("camera.yml", kOpenCvSample));
  ASSERT_TRUE(model.ok()) << model.error().message;
  EXPECT_EQ(model->width_px, 640);
  EXPECT_EQ(model->height_px, 480);
  EXPECT_EQ(model->fx_px, 5.3591573396163199e+02);
  EXPECT_EQ(model->fy_px, 5.3591573396163199e+02);
  EXPECT_EQ(model->cx_px, 3.4228315473308373e+02);
  EXPECT_EQ(model->cy_px, 2.3557082909788173e+02);
  EXPECT_EQ(model->distortion, DistortionModel::kRadialTangential);
  const std::vector<double> expected = {-2.6637260909660682e-01, -3.8588898922304653e-02,
                                        1.7831947042852964e-03, -2.8122100441115472e-04,
                                        2.3839153080878486e-01};
  EXPECT_EQ(model->distortion_coefficients, expected);
}

TEST_F(LoadCameraModelTest, ReadsFourCoefficientsAndARowVector) {
  std::string text = Replace(kOpenCvSample, "rows: 5\n   cols: 1", "rows: 1\n   cols: 4");
  text = Replace(text, ",\n       2.3839153080878486e-01 ]", " ]");
  const Result<CameraModel> model = LoadCameraModel(Write("camera.yml", text));
  ASSERT_TRUE(model.ok()) << model.error().message;
  EXPECT_EQ(model->distortion_coefficients.size(), 4u);
  EXPECT_EQ(model->distortion_coefficients[3], -2.8122100441115472e-04);
}

TEST_F(LoadCameraModelTest, ReadsAnOpenCvFisheyeCalibration) {
  std::string text = Replace(kOpenCvSample, "rows: 5\n   cols: 1", "rows: 4\n   cols: 1");
  text = Replace(text, ",\n       2.3839153080878486e-01 ]", " ]");
  for (const char* marker : {"distortion_model: fisheye\n", "fisheye_model: 1\n"}) {
    const Result<CameraModel> model = LoadCameraModel(Write("fisheye.yml", text + marker));
    ASSERT_TRUE(model.ok()) << model.error().message;
    EXPECT_EQ(model->distortion, DistortionModel::kEquidistant) << marker;
    EXPECT_EQ(model->distortion_coefficients.size(), 4u);
  }
  // A fisheye file with the 5 pinhole coefficients is a wrong count, not a silent truncation.
  ExpectError(std::string(kOpenCvSample) + "distortion_model: fisheye\n", ErrorCode::kParseError,
              "has 5 values");
}

TEST_F(LoadCameraModelTest, ReadsAKalibrRadTanCamchain) {
  const Result<CameraModel> model = LoadCameraModel(Write("camchain.yaml", kKalibrEuroc));
  ASSERT_TRUE(model.ok()) << model.error().message;
  EXPECT_EQ(model->width_px, 752);
  EXPECT_EQ(model->height_px, 480);
  EXPECT_EQ(model->fx_px, 458.654);
  EXPECT_EQ(model->fy_px, 457.296);
  EXPECT_EQ(model->cx_px, 367.215);
  EXPECT_EQ(model->cy_px, 248.375);
  EXPECT_EQ(model->distortion, DistortionModel::kRadialTangential);
  const std::vector<double> expected = {-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05};
  EXPECT_EQ(model->distortion_coefficients, expected);

  const Result<CameraModel> cam1 = LoadCameraModel(Write("camchain.yaml", kKalibrEuroc), "cam1");
  ASSERT_TRUE(cam1.ok()) << cam1.error().message;
  EXPECT_EQ(cam1->fx_px, 457.587);
  EXPECT_EQ(cam1->distortion_coefficients[0], -0.28368365);
}

TEST_F(LoadCameraModelTest, ReadsAKalibrEquidistantCamchain) {
  const Result<CameraModel> model = LoadCameraModel(Write("camchain.yaml", kKalibrTumVi));
  ASSERT_TRUE(model.ok()) << model.error().message;
  EXPECT_EQ(model->width_px, 512);
  EXPECT_EQ(model->distortion, DistortionModel::kEquidistant);
  EXPECT_EQ(model->distortion_coefficients.size(), 4u);
  EXPECT_EQ(model->distortion_coefficients[3], 0.00020293673591811182);
  EXPECT_EQ(model->fy_px, 190.9733070521226);
}

TEST_F(LoadCameraModelTest, ReadsAKalibrCameraWithoutDistortion) {
  std::string text =
      Replace(kKalibrTumVi, "distortion_model: equidistant", "distortion_model: none");
  text = Replace(text,
                 "distortion_coeffs: [0.0034823894022493434, 0.0007150348452162257, "
                 "-0.0020532361418706202,\n    0.00020293673591811182]",
                 "distortion_coeffs: []");
  const Result<CameraModel> model = LoadCameraModel(Write("camchain.yaml", text));
  ASSERT_TRUE(model.ok()) << model.error().message;
  EXPECT_EQ(model->distortion, DistortionModel::kNone);
  EXPECT_TRUE(model->distortion_coefficients.empty());
}

TEST_F(LoadCameraModelTest, MissingFileIsNotFound) {
  const Result<CameraModel> model = LoadCameraModel(folder_.path() / "nothing.yaml");
  ASSERT_FALSE(model.ok());
  EXPECT_EQ(model.error().code, ErrorCode::kNotFound);
  EXPECT_NE(model.error().message.find("nothing.yaml"), std::string::npos);
}

TEST_F(LoadCameraModelTest, MissingKeysAreNamed) {
  ExpectError(Replace(kOpenCvSample, "image_height: 480\n", ""), ErrorCode::kParseError,
              "missing key 'image_height'");
  ExpectError(Replace(kOpenCvSample, "distortion_coefficients:", "distortion:"),
              ErrorCode::kParseError, "missing key 'distortion_coefficients'");
  ExpectError(Replace(kOpenCvSample, "camera_matrix:", "intrinsic_matrix:"), ErrorCode::kParseError,
              "missing key 'camera_matrix'");
  ExpectError(Replace(kKalibrTumVi, "  resolution: [512, 512]\n", ""), ErrorCode::kParseError,
              "missing key 'cam0.resolution'");
  ExpectError(Replace(kKalibrTumVi, "  intrinsics:", "  intrinsic:"), ErrorCode::kParseError,
              "missing key 'cam0.intrinsics'");
  ExpectError(Replace(kKalibrTumVi, "  distortion_model: equidistant\n", ""),
              ErrorCode::kParseError, "missing key 'cam0.distortion_model'");
}

TEST_F(LoadCameraModelTest, WrongValueCountsAreRejected) {
  std::string three = Replace(kOpenCvSample, "rows: 5\n   cols: 1", "rows: 3\n   cols: 1");
  three = Replace(three, "1.7831947042852964e-03, -2.8122100441115472e-04,",
                  "1.7831947042852964e-03 ]");
  three = Replace(three, "       2.3839153080878486e-01 ]\n", "");
  ExpectError(three, ErrorCode::kParseError, "has 3 values");
  ExpectError(Replace(kKalibrEuroc, "[458.654, 457.296, 367.215, 248.375]", "[458.654, 457.296]"),
              ErrorCode::kParseError, "cam0.intrinsics: expected 4 values [fu, fv, pu, pv], got 2");
  ExpectError(Replace(kKalibrEuroc, "[-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05]",
                      "[-0.28340811, 0.07395907, 0.00019359]"),
              ErrorCode::kParseError, "cam0.distortion_coeffs: radtan takes 4 values, got 3");
  ExpectError(Replace(kKalibrEuroc, "resolution: [752, 480]", "resolution: [752]"),
              ErrorCode::kParseError, "cam0.resolution: expected 2 values");
  ExpectError(Replace(kKalibrEuroc, "[458.654, 457.296, 367.215, 248.375]",
                      "[458.654, fu, 367.215, 248.375]"),
              ErrorCode::kParseError, "cam0.intrinsics' holds a non-number");
}

TEST_F(LoadCameraModelTest, NonPositiveFocalLengthIsInvalid) {
  ExpectError(Replace(kKalibrEuroc, "[458.654, 457.296,", "[-458.654, 457.296,"),
              ErrorCode::kInvalidArgument, "focal lengths must be positive");
  ExpectError(Replace(kOpenCvSample, "5.3591573396163199e+02, 0., 3.4", "0., 0., 3.4"),
              ErrorCode::kInvalidArgument, "focal lengths must be positive");
  ExpectError(Replace(kOpenCvSample, "image_width: 640", "image_width: 0"),
              ErrorCode::kInvalidArgument, "image size must be positive");
}

TEST_F(LoadCameraModelTest, UnsupportedModelsAreRejectedNotApproximated) {
  ExpectError(Replace(kKalibrEuroc, "camera_model: pinhole", "camera_model: omni"),
              ErrorCode::kUnsupported, "camera_model 'omni' is not supported");
  ExpectError(Replace(kKalibrEuroc, "distortion_model: radtan", "distortion_model: fov"),
              ErrorCode::kUnsupported, "distortion_model 'fov' is not supported");
  ExpectError(std::string(kOpenCvSample) + "distortion_model: rational_polynomial\n",
              ErrorCode::kUnsupported, "distortion_model 'rational_polynomial'");
  ExpectError(
      Replace(kOpenCvSample, "5.3591573396163199e+02, 0., 3.4", "5.3591573396163199e+02, 2.5, 3.4"),
      ErrorCode::kUnsupported, "skew");
}

TEST_F(LoadCameraModelTest, MalformedAndForeignFilesAreParseErrors) {
  ExpectError("cam0: [unclosed\n  intrinsics: {\n", ErrorCode::kParseError, "malformed YAML");
  ExpectError("- 1\n- 2\n", ErrorCode::kParseError, "expected a YAML map");
  ExpectError("width: 640\nheight: 480\n", ErrorCode::kParseError, "neither an OpenCV calibration");
  ExpectError(Replace(kOpenCvSample, "rows: 3\n   cols: 3", "rows: 2\n   cols: 3"),
              ErrorCode::kParseError, "camera_matrix");
}

TEST_F(LoadCameraModelTest, AbsentKalibrCameraIsNotFoundAndListsTheCameras) {
  ExpectError(kKalibrEuroc, ErrorCode::kNotFound, "no camera 'cam2'", "cam2");
  ExpectError(kKalibrEuroc, ErrorCode::kNotFound, "cam0, cam1", "cam2");
}

}  // namespace
}  // namespace radcal::camera
