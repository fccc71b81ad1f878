#include "radcal/camera/camera_model.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/calib3d.hpp>
#include <vector>

namespace radcal::camera {
namespace {

// EuRoC MAV cam0 (Kalibr camchain of the V1 sequences), the radial-tangential reference.
CameraModel EurocCam0() {
  CameraModel model;
  model.width_px = 752;
  model.height_px = 480;
  model.fx_px = 458.654;
  model.fy_px = 457.296;
  model.cx_px = 367.215;
  model.cy_px = 248.375;
  model.distortion = DistortionModel::kRadialTangential;
  model.distortion_coefficients = {-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05};
  return model;
}

// The same lens with a fifth (k3) coefficient, so every term of OpenCV's 5-vector is exercised.
// (A negative k3 of this size would fold the radial map before the image corner: r (1 + k1 r^2 +
// k2 r^4 + k3 r^6) peaks below the corner's distorted radius, which then has no preimage.)
CameraModel EurocCam0WithK3() {
  CameraModel model = EurocCam0();
  model.distortion_coefficients.push_back(0.01);
  return model;
}

// TUM VI cam0 (Kalibr equidistant, 512 x 512 fisheye with ~190 degree lens cropped by the sensor).
CameraModel TumViCam0() {
  CameraModel model;
  model.width_px = 512;
  model.height_px = 512;
  model.fx_px = 190.97847715128717;
  model.fy_px = 190.9733070521226;
  model.cx_px = 254.93170605935475;
  model.cy_px = 256.8974428996504;
  model.distortion = DistortionModel::kEquidistant;
  model.distortion_coefficients = {0.0034823894022493434, 0.0007150348452162257,
                                   -0.0020532361418706202, 0.00020293673591811182};
  return model;
}

// TUM VI's equidistant coefficients behind a longer lens (300 px on 640 x 480), so that the whole
// image is within 77 degrees of the optical axis and every pixel has a ray in front of the camera.
CameraModel Equidistant640() {
  CameraModel model = TumViCam0();
  model.width_px = 640;
  model.height_px = 480;
  model.fx_px = 300.0;
  model.fy_px = 301.5;
  model.cx_px = 321.25;
  model.cy_px = 238.75;
  return model;
}

CameraModel Pinhole() {
  CameraModel model;
  model.width_px = 640;
  model.height_px = 480;
  model.fx_px = 500.0;
  model.fy_px = 490.0;
  model.cx_px = 319.5;
  model.cy_px = 239.5;
  return model;
}

std::vector<Eigen::Vector2d> ImageGrid(const CameraModel& model, double step_px) {
  std::vector<Eigen::Vector2d> pixels;
  for (double v = 0.0; v <= model.height_px - 1.0; v += step_px) {
    for (double u = 0.0; u <= model.width_px - 1.0; u += step_px) pixels.emplace_back(u, v);
  }
  // The four extreme corners, where distortion is strongest, whatever the step.
  const double w = model.width_px - 1.0;
  const double h = model.height_px - 1.0;
  pixels.emplace_back(w, 0.0);
  pixels.emplace_back(0.0, h);
  pixels.emplace_back(w, h);
  return pixels;
}

// Camera-frame points whose pixels cover the image, from the exact inverse of each model.
std::vector<Eigen::Vector3d> PointsInView(const CameraModel& model) {
  std::vector<Eigen::Vector3d> points;
  double depth = 0.5;
  for (const Eigen::Vector2d& pixel : ImageGrid(model, 16.0)) {
    const std::optional<Eigen::Vector3d> bearing = model.Bearing(pixel);
    if (!bearing) continue;
    points.push_back(depth * *bearing);
    depth = depth > 20.0 ? 0.5 : depth * 1.3;
  }
  return points;
}

std::vector<cv::Point3d> ToCv(const std::vector<Eigen::Vector3d>& points) {
  std::vector<cv::Point3d> out;
  for (const Eigen::Vector3d& p : points) out.emplace_back(p.x(), p.y(), p.z());
  return out;
}

// Project and cv::projectPoints evaluate the same closed form in double precision; pixels of a few
// hundred px agree to round-off, 1e-9 px leaves a margin of 1e4 over it.
constexpr double kSameFormulaTolerancePx = 1e-9;
// Undistort stops at a normalised residual of 1e-13, i.e. < 1e-10 px at these focal lengths.
constexpr double kRoundTripTolerancePx = 1e-9;
// OpenCV's inverses iterate to their own criteria; at 1e-6 px both are far below pixel noise.
constexpr double kOpenCvInverseTolerancePx = 1e-6;

TEST(CameraModelTest, IsValidChecksSizeFocalLengthAndCoefficientCount) {
  std::string error;
  EXPECT_TRUE(EurocCam0().IsValid(&error)) << error;
  EXPECT_TRUE(TumViCam0().IsValid(&error)) << error;
  EXPECT_TRUE(Pinhole().IsValid(&error)) << error;

  CameraModel model = Pinhole();
  model.fx_px = 0.0;
  EXPECT_FALSE(model.IsValid(&error));
  EXPECT_NE(error.find("focal"), std::string::npos) << error;

  model = Pinhole();
  model.width_px = 0;
  EXPECT_FALSE(model.IsValid(&error));
  EXPECT_NE(error.find("size"), std::string::npos) << error;

  model = EurocCam0();
  model.distortion_coefficients.resize(3);
  EXPECT_FALSE(model.IsValid(&error));
  EXPECT_NE(error.find("got 3"), std::string::npos) << error;

  model = TumViCam0();
  model.distortion_coefficients.push_back(0.0);
  EXPECT_FALSE(model.IsValid(&error));
  EXPECT_NE(error.find("got 5"), std::string::npos) << error;

  model = Pinhole();
  model.distortion_coefficients = {0.1};
  EXPECT_FALSE(model.IsValid(&error));

  model = EurocCam0();
  model.distortion_coefficients[1] = std::nan("");
  EXPECT_FALSE(model.IsValid(&error));
}

TEST(CameraModelTest, CameraMatrixHoldsTheIntrinsics) {
  const cv::Matx33d K = EurocCam0().CameraMatrix();
  EXPECT_EQ(K(0, 0), 458.654);
  EXPECT_EQ(K(1, 1), 457.296);
  EXPECT_EQ(K(0, 2), 367.215);
  EXPECT_EQ(K(1, 2), 248.375);
  EXPECT_EQ(K(0, 1), 0.0);
  EXPECT_EQ(K(2, 2), 1.0);
}

TEST(CameraModelTest, ProjectRejectsPointsBehindTheCamera) {
  for (const CameraModel& model : {Pinhole(), EurocCam0(), TumViCam0()}) {
    EXPECT_FALSE(model.Project(Eigen::Vector3d(0.1, 0.2, -1.0)));
    EXPECT_FALSE(model.Project(Eigen::Vector3d(0.1, 0.2, 0.0)));
    EXPECT_TRUE(model.Project(Eigen::Vector3d(0.1, 0.2, 1.0)));
  }
}

TEST(CameraModelTest, PinholeProjectIsTheIntrinsicMatrix) {
  const CameraModel model = Pinhole();
  const Eigen::Vector2d pixel = *model.Project(Eigen::Vector3d(0.4, -0.3, 2.0));
  EXPECT_NEAR(pixel.x(), 500.0 * 0.2 + 319.5, 1e-12);
  EXPECT_NEAR(pixel.y(), 490.0 * -0.15 + 239.5, 1e-12);
}

TEST(CameraModelTest, RadialTangentialProjectMatchesCvProjectPoints) {
  for (const CameraModel& model : {EurocCam0(), EurocCam0WithK3()}) {
    const std::vector<Eigen::Vector3d> points = PointsInView(model);
    ASSERT_GT(points.size(), 500u);
    std::vector<cv::Point2d> expected;
    cv::projectPoints(ToCv(points), cv::Vec3d::zeros(), cv::Vec3d::zeros(), model.CameraMatrix(),
                      model.distortion_coefficients, expected);
    for (std::size_t i = 0; i < points.size(); ++i) {
      const Eigen::Vector2d pixel = *model.Project(points[i]);
      EXPECT_NEAR(pixel.x(), expected[i].x, kSameFormulaTolerancePx) << i;
      EXPECT_NEAR(pixel.y(), expected[i].y, kSameFormulaTolerancePx) << i;
    }
  }
}

TEST(CameraModelTest, EquidistantProjectMatchesCvFisheyeProjectPoints) {
  const CameraModel model = Equidistant640();
  const std::vector<Eigen::Vector3d> points = PointsInView(model);
  ASSERT_GT(points.size(), 500u);
  std::vector<cv::Point2d> expected;
  cv::fisheye::projectPoints(ToCv(points), expected, cv::Vec3d::zeros(), cv::Vec3d::zeros(),
                             model.CameraMatrix(), model.distortion_coefficients);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector2d pixel = *model.Project(points[i]);
    EXPECT_NEAR(pixel.x(), expected[i].x, kSameFormulaTolerancePx) << i;
    EXPECT_NEAR(pixel.y(), expected[i].y, kSameFormulaTolerancePx) << i;
  }
}

TEST(CameraModelTest, UndistortThenProjectReturnsEveryPixelOfTheImage) {
  for (const CameraModel& model : {Pinhole(), EurocCam0(), EurocCam0WithK3(), Equidistant640()}) {
    double worst_px = 0.0;
    for (const Eigen::Vector2d& pixel : ImageGrid(model, 3.0)) {
      const std::optional<Eigen::Vector2d> x = model.Undistort(pixel);
      ASSERT_TRUE(x) << ToString(model.distortion) << " pixel " << pixel.transpose();
      const Eigen::Vector2d back = *model.Project(Eigen::Vector3d(x->x(), x->y(), 1.0));
      worst_px = std::max(worst_px, (back - pixel).norm());
    }
    EXPECT_LT(worst_px, kRoundTripTolerancePx) << ToString(model.distortion);
  }
}

TEST(CameraModelTest, ProjectThenUndistortReturnsTheNormalisedPoint) {
  for (const CameraModel& model : {EurocCam0(), Equidistant640()}) {
    for (const Eigen::Vector3d& p_c : PointsInView(model)) {
      const Eigen::Vector2d x = p_c.head<2>() / p_c.z();
      const std::optional<Eigen::Vector2d> back = model.Undistort(*model.Project(p_c));
      ASSERT_TRUE(back);
      // Newton stops at a distorted residual of 1e-13; the inverse map amplifies it by about
      // 1 + |x|^2 (d tan(theta) / d theta for equidistant, similar for these radtan lenses), and
      // round-off adds a few 1e-16 (1 + |x|^2). 1e-11 (1 + |x|^2) leaves a factor of 100.
      EXPECT_LT((*back - x).norm(), 1e-11 * (1.0 + x.squaredNorm())) << x.transpose();
    }
  }
}

TEST(CameraModelTest, RadialTangentialUndistortMatchesCvUndistortPoints) {
  for (const CameraModel& model : {EurocCam0(), EurocCam0WithK3()}) {
    std::vector<cv::Point2d> pixels;
    for (const Eigen::Vector2d& p : ImageGrid(model, 8.0)) pixels.emplace_back(p.x(), p.y());
    std::vector<cv::Point2d> expected;
    // The default 5 iterations are far from converged in the corners; iterate to round-off.
    cv::undistortPoints(
        pixels, expected, model.CameraMatrix(), model.distortion_coefficients, cv::noArray(),
        cv::noArray(),
        cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 500, 1e-14));
    for (std::size_t i = 0; i < pixels.size(); ++i) {
      const Eigen::Vector2d x = *model.Undistort(Eigen::Vector2d(pixels[i].x, pixels[i].y));
      EXPECT_NEAR(model.fx_px * (x.x() - expected[i].x), 0.0, kOpenCvInverseTolerancePx) << i;
      EXPECT_NEAR(model.fy_px * (x.y() - expected[i].y), 0.0, kOpenCvInverseTolerancePx) << i;
    }
  }
}

TEST(CameraModelTest, EquidistantUndistortMatchesCvFisheyeUndistortPoints) {
  const CameraModel model = Equidistant640();
  std::vector<cv::Point2d> pixels;
  for (const Eigen::Vector2d& p : ImageGrid(model, 8.0)) pixels.emplace_back(p.x(), p.y());
  std::vector<cv::Point2d> expected;
  cv::fisheye::undistortPoints(
      pixels, expected, model.CameraMatrix(), model.distortion_coefficients, cv::noArray(),
      cv::noArray(), cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-14));
  for (std::size_t i = 0; i < pixels.size(); ++i) {
    const Eigen::Vector2d x = *model.Undistort(Eigen::Vector2d(pixels[i].x, pixels[i].y));
    EXPECT_NEAR(model.fx_px * (x.x() - expected[i].x), 0.0, kOpenCvInverseTolerancePx) << i;
    EXPECT_NEAR(model.fy_px * (x.y() - expected[i].y), 0.0, kOpenCvInverseTolerancePx) << i;
  }
}

TEST(CameraModelTest, UndistortPointsAgreesWithUndistortAndFlagsFailures) {
  CameraModel model = EurocCam0();
  // k1 = -0.5 folds the radial map at r^2 = 2/3, where the distorted radius peaks at ~0.544: a
  // pixel further out than that from the centre has no preimage at all.
  model.distortion_coefficients = {-0.5, 0.0, 0.0, 0.0};
  const Eigen::Vector2d unreachable(model.cx_px + 0.8 * model.fx_px, model.cy_px);
  EXPECT_FALSE(model.Undistort(unreachable));

  std::vector<cv::Point2f> pixels = {{200.0f, 150.0f},
                                     {367.0f, 248.0f},
                                     {static_cast<float>(unreachable.x()), 248.375f},
                                     {500.5f, 300.25f}};
  std::vector<cv::Point2f> normalised;
  model.UndistortPoints(pixels, &normalised);
  ASSERT_EQ(normalised.size(), pixels.size());
  EXPECT_TRUE(std::isnan(normalised[2].x) && std::isnan(normalised[2].y));
  for (std::size_t i : {0u, 1u, 3u}) {
    const std::optional<Eigen::Vector2d> x =
        model.Undistort(Eigen::Vector2d(pixels[i].x, pixels[i].y));
    ASSERT_TRUE(x) << i;
    // Rounding to float: half an ulp of |x| < 2 is 1.2e-7.
    EXPECT_NEAR(normalised[i].x, x->x(), 1.2e-7) << i;
    EXPECT_NEAR(normalised[i].y, x->y(), 1.2e-7) << i;
  }
}

TEST(CameraModelTest, EquidistantUndistortRejectsRaysAtOrBeyondNinetyDegrees) {
  CameraModel model = TumViCam0();
  model.distortion_coefficients = {0.0, 0.0, 0.0, 0.0};
  // theta_d = theta with zero coefficients: a distorted radius of pi/2 (in focal units) is 90 deg.
  const double radius_px = 1.6 * model.fx_px;
  EXPECT_FALSE(model.Undistort(Eigen::Vector2d(model.cx_px + radius_px, model.cy_px)));
  const double inside_px = 1.5 * model.fx_px;
  const std::optional<Eigen::Vector2d> x =
      model.Undistort(Eigen::Vector2d(model.cx_px + inside_px, model.cy_px));
  ASSERT_TRUE(x);
  EXPECT_NEAR(x->x(), std::tan(1.5), 1e-9);
}

TEST(CameraModelTest, FisheyeCornersBeyondNinetyDegreesHaveNoRayInFront) {
  // TUM VI's 190 degree lens: the image corners are about 1.9 rad from the axis, the inscribed
  // circle of the image (radius 255 px, theta_d ~ 1.34 rad) is in front of the camera.
  const CameraModel model = TumViCam0();
  EXPECT_FALSE(model.Undistort(Eigen::Vector2d(0.0, 0.0)));
  EXPECT_FALSE(model.Bearing(Eigen::Vector2d(511.0, 511.0)));
  for (double angle = 0.0; angle < 6.28; angle += 0.1) {
    const Eigen::Vector2d pixel(model.cx_px + 250.0 * std::cos(angle),
                                model.cy_px + 250.0 * std::sin(angle));
    const std::optional<Eigen::Vector3d> bearing = model.Bearing(pixel);
    ASSERT_TRUE(bearing) << angle;
    EXPECT_LT((*model.Project(*bearing) - pixel).norm(), kRoundTripTolerancePx);
  }
}

TEST(CameraModelTest, BearingIsAUnitRayThatProjectsBackOntoThePixel) {
  for (const CameraModel& model : {Pinhole(), EurocCam0(), Equidistant640()}) {
    for (const Eigen::Vector2d& pixel : ImageGrid(model, 37.0)) {
      const std::optional<Eigen::Vector3d> bearing = model.Bearing(pixel);
      ASSERT_TRUE(bearing);
      EXPECT_NEAR(bearing->norm(), 1.0, 1e-15);
      EXPECT_GT(bearing->z(), 0.0);
      const Eigen::Vector2d back = *model.Project(7.5 * *bearing);
      EXPECT_LT((back - pixel).norm(), kRoundTripTolerancePx);
    }
  }
}

TEST(CameraModelTest, DistortIsTheIdentityWithoutDistortion) {
  const Eigen::Vector2d x(0.3, -0.2);
  EXPECT_EQ(Pinhole().Distort(x), x);
  EXPECT_EQ(TumViCam0().Distort(Eigen::Vector2d::Zero()), Eigen::Vector2d::Zero());
}

}  // namespace
}  // namespace radcal::camera
