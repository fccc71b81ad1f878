// AprilTagPoseEstimator on rendered tags: a grid layout along the simulator's camera trajectory
// (accuracy and covariance consistency), a single tag, partial views, missing tags and garbage.
#include "radcal/fiducial/apriltag_pose_estimator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "fiducial_test_support.hpp"
#include "radcal/render/renderer.hpp"
#include "rendered_sequence.hpp"

namespace radcal::fiducial {
namespace {

// 4 x 3 tags of 12 cm, 3 cm apart (a 0.57 m x 0.42 m board), centred where the scenario puts its
// checkerboard: T_w_layout shifts the layout so that its centre is the board's centre.
struct GridTarget {
  sim::CheckerboardOptions board;  // only for the scenario's placement
  AprilTagLayout layout;
  geometry::SE3<double> T_w_layout;
};

GridTarget MakeGridTarget() {
  GridTarget target;
  target.board.squares_x = 12;
  target.board.squares_y = 9;
  target.board.square_size_m = 0.06;
  target.board.distance_m = 1.2;
  target.layout = AprilTagLayout::Grid(4, 3, 0.12, 0.03);
  const Eigen::Vector3d board_centre_w(0.5 * 10 * 0.06, 0.5 * 7 * 0.06, 0.0);
  const Eigen::Vector3d layout_centre(0.5 * (4 * 0.12 + 3 * 0.03), 0.5 * (3 * 0.12 + 2 * 0.03),
                                      0.0);
  target.T_w_layout.t = board_centre_w - layout_centre;
  return target;
}

AprilTagPoseEstimator MakeEstimator(const camera::CameraModel& camera,
                                    const AprilTagOptions& options) {
  Result<AprilTagPoseEstimator> estimator = AprilTagPoseEstimator::Create(camera, options);
  EXPECT_TRUE(estimator.ok()) << (estimator.ok() ? "" : estimator.error().message);
  return std::move(estimator).value();
}

// 8 s at 10 Hz with radtan distortion and intensity noise. The tag corners' noise is measured
// (libapriltag fits lines to whole edges, so its corners are less noisy than a chessboard's at
// the same intensity noise); the poses must be consistent with their covariance (mean NEES within
// four standard deviations sqrt(12 / M) of 6, M >= 30) and every frame with a tag in view must
// give a pose in the layout frame.
TEST(AprilTagPoseEstimator, GridSequenceIsAccurateAndConsistent) {
  const camera::CameraModel camera = test::TestCamera(camera::DistortionModel::kRadialTangential);
  const GridTarget target = MakeGridTarget();
  AprilTagOptions options;
  options.layout = target.layout;
  AprilTagPoseEstimator estimator = MakeEstimator(camera, options);
  render::RenderScene scene = test::AprilTagScene(estimator.family(), target.layout);
  for (render::TexturedPlane& plane : scene.planes)
    plane.T_w_plane = target.T_w_layout * plane.T_w_plane;
  const sim::Scenario scenario = test::AgileBoardScenario(target.board, 8.0, 7);
  const render::Renderer renderer(camera, 3);
  const geometry::SE3<double> T_layout_w = target.T_w_layout.Inverse();

  int poses = 0;
  double nees_sum = 0.0;
  double corner_sq_sum = 0.0;
  int corner_coordinates = 0;
  double rotation_sq_sum = 0.0;
  double translation_sq_sum = 0.0;
  const std::vector<geometry::SE3<double>> truth = test::TruePoses(scenario);
  for (std::size_t j = 0; j < truth.size(); ++j) {
    const geometry::SE3<double> T_layout_c = T_layout_w * truth[j];
    render::RenderOptions render_options;
    render_options.noise_sigma_gray = 50.0;
    render_options.noise_seed = 100 + j;
    const cv::Mat image = renderer.Render(scene, truth[j], render_options);
    std::vector<Eigen::Vector3d> points_w;
    std::vector<Eigen::Vector2d> pixels_px;
    std::string message;
    if (estimator.DetectCorners(image, &points_w, &pixels_px, &message) != FiducialStatus::kOk) {
      // Only a frame with no whole tag in view may miss.
      for (const AprilTagLayout::Tag& tag : target.layout.tags) {
        const std::array<Eigen::Vector3d, 4> c = tag.CornersInLayout();
        EXPECT_FALSE(test::AllInView(camera, T_layout_c, {c.begin(), c.end()}, 10.0))
            << "frame " << j << ": tag " << tag.id << " in view but " << message;
      }
      continue;
    }
    const geometry::SE3<double> T_c_layout = T_layout_c.Inverse();
    for (std::size_t i = 0; i < points_w.size(); ++i) {
      corner_sq_sum +=
          (pixels_px[i] - camera.Project(T_c_layout * points_w[i]).value()).squaredNorm();
      corner_coordinates += 2;
    }
    const FiducialPose pose = estimator.Estimate(image);
    ASSERT_TRUE(pose.ok()) << "frame " << j << ": " << pose.message;
    ++poses;
    nees_sum += test::Nees(pose, T_layout_c);
    const test::PoseErrorValues e = test::PoseError(pose.T_wc, T_layout_c);
    rotation_sq_sum += e.rotation_rad * e.rotation_rad;
    translation_sq_sum += e.translation_m * e.translation_m;
  }
  ASSERT_GE(poses, 30);
  const double corner_sigma_px = std::sqrt(corner_sq_sum / corner_coordinates);
  EXPECT_LT(corner_sigma_px, 0.3);
  const double mean_nees = nees_sum / poses;
  EXPECT_GT(mean_nees, 3.5);
  EXPECT_LT(mean_nees, 8.5);
  RecordProperty("poses", poses);
  RecordProperty("corner_sigma_px", std::to_string(corner_sigma_px));
  RecordProperty("mean_nees", std::to_string(mean_nees));
  RecordProperty("rms_rotation_deg",
                 std::to_string(std::sqrt(rotation_sq_sum / poses) * 180.0 / std::numbers::pi));
  RecordProperty("rms_translation_mm", std::to_string(std::sqrt(translation_sq_sum / poses) * 1e3));
}

// One tag seen head-on from 0.8 m, no noise: four corners, the world is the tag frame.
TEST(AprilTagPoseEstimator, SingleTagGivesItsFrame) {
  const camera::CameraModel camera = test::TestCamera(camera::DistortionModel::kEquidistant);
  AprilTagOptions options;
  options.layout = AprilTagLayout::SingleTag(5, 0.16);
  AprilTagPoseEstimator estimator = MakeEstimator(camera, options);
  const render::RenderScene scene = test::AprilTagScene(estimator.family(), options.layout);
  geometry::SE3<double> T_wc;
  T_wc.R = geometry::ExpSO3<double>(Eigen::Vector3d(0.3, 0.2, 2.0));
  T_wc.t = -(T_wc.R * Eigen::Vector3d(0.02, -0.01, 0.8));
  const FiducialPose pose = estimator.Estimate(render::RenderImage(scene, camera, T_wc, {}));
  ASSERT_TRUE(pose.ok()) << pose.message;
  EXPECT_EQ(pose.point_count, 4u);
  const test::PoseErrorValues e = test::PoseError(pose.T_wc, T_wc);
  EXPECT_LT(e.rotation_rad * 180.0 / std::numbers::pi, 1.0);
  EXPECT_LT(e.translation_m, 0.01);
  EXPECT_LT(pose.reprojection_rms_px, 0.3);
}

// sqrt(trace) of the translation covariance [m].
double TranslationSigma(const FiducialPose& pose) {
  return std::sqrt(pose.covariance.bottomRightCorner<3, 3>().trace());
}

// A head-on view is the weakest geometry for a planar target (its tilt is seen only through
// perspective), and even without noise libapriltag's corners carry a systematic error of
// 0.1-0.25 px on rendered tags, so the poses are checked against three of their own standard
// deviations (~1 cm here) rather than a fixed tolerance.
// A layout seen partly still gives the layout frame; demanding more corners than one tag has
// turns the same view into too_few_points; a tag that is not in the layout is ignored.
TEST(AprilTagPoseEstimator, PartialViewsAndUnknownTags) {
  const camera::CameraModel camera = test::TestCamera(camera::DistortionModel::kNone);
  const AprilTagLayout grid = AprilTagLayout::Grid(2, 1, 0.12, 0.03);
  AprilTagOptions options;
  options.layout = AprilTagLayout::SingleTag(0, 0.12);  // tag 1 is not in this layout
  AprilTagPoseEstimator single = MakeEstimator(camera, options);
  const render::RenderScene scene = test::AprilTagScene(single.family(), grid);
  geometry::SE3<double> T_wc;
  T_wc.t = Eigen::Vector3d(0.135, 0.0, -0.7);
  const cv::Mat image = render::RenderImage(scene, camera, T_wc, {});
  const FiducialPose from_single = single.Estimate(image);
  ASSERT_TRUE(from_single.ok()) << from_single.message;
  EXPECT_EQ(from_single.point_count, 4u);
  // The single-tag world is tag 0's own frame, centred on it.
  const geometry::SE3<double> T_tag0_c = grid.Find(0)->T_layout_tag.Inverse() * T_wc;
  EXPECT_LT(test::PoseError(from_single.T_wc, T_tag0_c).translation_m,
            3.0 * TranslationSigma(from_single));

  options.pnp.min_points = 8;
  AprilTagPoseEstimator strict = MakeEstimator(camera, options);
  EXPECT_EQ(strict.Estimate(image).status, FiducialStatus::kTooFewPoints);

  options.layout = grid;
  AprilTagPoseEstimator both = MakeEstimator(camera, options);
  const FiducialPose from_both = both.Estimate(image);
  ASSERT_TRUE(from_both.ok()) << from_both.message;
  EXPECT_EQ(from_both.point_count, 8u);
  EXPECT_LT(test::PoseError(from_both.T_wc, T_wc).translation_m, 3.0 * TranslationSigma(from_both));
}

TEST(AprilTagPoseEstimator, GarbageImagesGiveNoPose) {
  const camera::CameraModel camera = test::TestCamera(camera::DistortionModel::kRadialTangential);
  AprilTagPoseEstimator estimator = MakeEstimator(camera, AprilTagOptions{});
  cv::Mat noise(480, 640, CV_8UC1);
  cv::randu(noise, 0, 256);
  EXPECT_EQ(estimator.Estimate(cv::Mat::zeros(480, 640, CV_8UC1)).status,
            FiducialStatus::kNotFound);
  const FiducialPose from_noise = estimator.Estimate(noise);
  EXPECT_EQ(from_noise.status, FiducialStatus::kNotFound);
  EXPECT_NE(from_noise.message.find("tag36h11"), std::string::npos) << from_noise.message;
  EXPECT_EQ(estimator.Estimate(cv::Mat::zeros(480, 641, CV_8UC1)).status,
            FiducialStatus::kInvalidImage);
  EXPECT_EQ(estimator.Estimate(cv::Mat()).status, FiducialStatus::kInvalidImage);
  EXPECT_EQ(estimator.Estimate(cv::Mat::zeros(480, 640, CV_16UC1)).status,
            FiducialStatus::kInvalidImage);
  // A view into a non-continuous buffer is handled too.
  cv::Mat big(600, 800, CV_8UC1, cv::Scalar(200));
  EXPECT_EQ(estimator.Estimate(big(cv::Rect(10, 10, 640, 480))).status, FiducialStatus::kNotFound);
}

TEST(AprilTagPoseEstimator, CreateRejectsBadOptions) {
  const camera::CameraModel camera = test::TestCamera(camera::DistortionModel::kNone);
  AprilTagOptions options;
  options.family = "tag99h1";
  Result<AprilTagPoseEstimator> unknown = AprilTagPoseEstimator::Create(camera, options);
  ASSERT_FALSE(unknown.ok());
  EXPECT_EQ(unknown.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(unknown.error().message.find("tag36h11"), std::string::npos);

  options = AprilTagOptions{};
  options.layout = AprilTagLayout::SingleTag(600, 0.1);  // tag36h11 has 587 codes
  Result<AprilTagPoseEstimator> out_of_range = AprilTagPoseEstimator::Create(camera, options);
  ASSERT_FALSE(out_of_range.ok());
  EXPECT_EQ(out_of_range.error().code, ErrorCode::kOutOfRange);

  options = AprilTagOptions{};
  options.layout.tags.push_back(options.layout.tags.front());
  EXPECT_FALSE(AprilTagPoseEstimator::Create(camera, options).ok());
}

TEST(AprilTagFamily, ImagesAndNames) {
  Result<AprilTagFamily> family = AprilTagFamily::Create("tag36h11");
  ASSERT_TRUE(family.ok());
  EXPECT_EQ(family->code_count(), 587);
  EXPECT_EQ(family->total_width_cells(), 10);
  EXPECT_EQ(family->border_width_cells(), 8);
  const Result<cv::Mat> image = family->Image(3);
  ASSERT_TRUE(image.ok());
  EXPECT_EQ(image->rows, 10);
  EXPECT_EQ(image->type(), CV_8UC1);
  EXPECT_EQ(image->at<std::uint8_t>(0, 0), 255);  // white outer border
  EXPECT_EQ(image->at<std::uint8_t>(1, 1), 0);    // black border
  EXPECT_FALSE(family->Image(587).ok());
  for (const std::string& name : AprilTagFamily::KnownNames()) {
    EXPECT_TRUE(AprilTagFamily::Create(name).ok()) << name;
  }
}

}  // namespace
}  // namespace radcal::fiducial
