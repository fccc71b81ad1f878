// ChessboardTracker along the rendered agile sequence: it finds the board wherever a single-frame
// search does, gives the same poses, mostly searches near the last board only, and falls back to
// the whole image when the board was lost.
#include "radcal/fiducial/chessboard_tracker.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <vector>

#include "fiducial_test_support.hpp"
#include "radcal/render/renderer.hpp"
#include "rendered_sequence.hpp"

namespace radcal::fiducial {
namespace {

// 10 Hz frames of the agile trajectory: up to ~10 degrees between frames, and the board leaves
// the view now and then.
TEST(ChessboardTracker, FindsWhatASingleFrameSearchFindsWithTheSamePoses) {
  const camera::CameraModel camera = test::TestCamera(camera::DistortionModel::kRadialTangential);
  const sim::CheckerboardOptions board = test::ChessboardTestBoard();
  const sim::Scenario scenario = test::AgileBoardScenario(board, 10.0, 21);
  const render::RenderScene scene =
      render::CheckerboardScene(board, geometry::SE3<double>::Identity());
  const render::Renderer renderer(camera, 3);
  const ChessboardPoseEstimator single(camera, test::ChessboardOptionsFor(board));
  ChessboardTracker tracker(single);

  int single_poses = 0;
  double max_difference_nees = 0.0;
  double tracked_sq_error = 0.0;
  double single_sq_error = 0.0;
  int lost_and_found_again = 0;
  bool had_board = false;
  const std::vector<geometry::SE3<double>> truth = test::TruePoses(scenario);
  for (std::size_t j = 0; j < truth.size(); ++j) {
    render::RenderOptions render_options;
    render_options.noise_sigma_gray = 50.0;
    render_options.noise_seed = 7000 + j;
    const cv::Mat image = renderer.Render(scene, truth[j], render_options);
    const FiducialPose expected = single.Estimate(image);
    const std::uint64_t whole_before = tracker.counters().whole_image_searches;
    const FiducialPose tracked = tracker.Track(image);
    SCOPED_TRACE("frame " + std::to_string(j));
    if (expected.ok()) {
      ++single_poses;
      ASSERT_TRUE(tracked.ok()) << tracked.message;
      // Under 50 gray levels of noise cornerSubPix ends a little differently from a different
      // start (the region's coarse corners are not the whole image's), so the poses differ by a
      // part of their own uncertainty, not by nothing: measured up to 1.6 in NEES units, where
      // two independent estimates would differ by 12 on average (twice the dimension).
      const double difference_nees = test::Nees(tracked, expected.T_wc);
      EXPECT_LT(difference_nees, 3.0);
      max_difference_nees = std::max(max_difference_nees, difference_nees);
      tracked_sq_error += test::Nees(tracked, truth[j]);
      single_sq_error += test::Nees(expected, truth[j]);
      if (!had_board) {
        EXPECT_EQ(tracker.counters().whole_image_searches, whole_before + 1);
        ++lost_and_found_again;
      }
    }
    if (!tracked.ok()) {
      EXPECT_FALSE(tracker.NextSearchRegion().has_value());
    }
    had_board = tracked.ok();
  }
  const ChessboardTrackerCounters& counters = tracker.counters();
  EXPECT_EQ(counters.frames, truth.size());
  EXPECT_GE(counters.poses, static_cast<std::uint64_t>(single_poses));
  EXPECT_GT(single_poses, 40);
  // The point of tracking: nearly every pose after the first comes from the small region.
  EXPECT_GE(counters.found_near_last + static_cast<std::uint64_t>(lost_and_found_again),
            counters.poses);
  EXPECT_GE(lost_and_found_again, 2) << "the sequence should lose and regain the board";
  // Just as accurate: the summed NEES against the truth is the same within a few percent.
  EXPECT_NEAR(tracked_sq_error / single_sq_error, 1.0, 0.05);
  std::printf("largest tracked-vs-single NEES %.3f, NEES sums tracked %.1f single %.1f\n",
              max_difference_nees, tracked_sq_error, single_sq_error);
}

TEST(ChessboardTracker, RegionFollowsTheBoardAndResetForgetsIt) {
  const camera::CameraModel camera = test::TestCamera(camera::DistortionModel::kRadialTangential);
  const sim::CheckerboardOptions board = test::ChessboardTestBoard();
  ChessboardTracker tracker(ChessboardPoseEstimator(camera, test::ChessboardOptionsFor(board)));
  EXPECT_FALSE(tracker.NextSearchRegion().has_value());

  const render::RenderScene scene =
      render::CheckerboardScene(board, geometry::SE3<double>::Identity());
  const Eigen::Vector3d centre_w(0.33, 0.24, 0.0);
  geometry::SE3<double> T_wc;
  T_wc.t = centre_w - Eigen::Vector3d(0.0, 0.0, 1.4);
  ASSERT_TRUE(tracker.Track(render::RenderImage(scene, camera, T_wc, {})).ok());
  const cv::Rect first = tracker.NextSearchRegion().value();
  // The inner corners span 0.6 m x 0.42 m, 214 x 150 px at 1.4 m; the region adds 1.5 corner
  // spacings (21 px) on each side and is well under half the image.
  const double spacing_px = 500.0 * 0.06 / 1.4;
  EXPECT_NEAR(first.width, 10 * spacing_px + 3.0 * spacing_px, 4.0);
  EXPECT_NEAR(first.height, 7 * spacing_px + 3.0 * spacing_px, 4.0);
  EXPECT_LT(first.area(), camera.width_px * camera.height_px / 3);

  // Move the camera 3 cm to the right: the board moves left in the image by `shift`, and the
  // next region is moved on by that motion once more and widened by it (its left edge moves by
  // three times the shift).
  T_wc.t.x() += 0.03;
  ASSERT_TRUE(tracker.Track(render::RenderImage(scene, camera, T_wc, {})).ok());
  const cv::Rect second = tracker.NextSearchRegion().value();
  const double shift_px = 500.0 * 0.03 / 1.4;
  EXPECT_NEAR(second.x - first.x, -3.0 * shift_px, 2.0);
  EXPECT_NEAR(second.width - first.width, 2.0 * shift_px, 2.0);
  EXPECT_EQ(tracker.counters().found_near_last, 1u);

  // An image of the wrong size is refused without a second, whole-image search, and the track
  // is dropped.
  const std::uint64_t whole_before = tracker.counters().whole_image_searches;
  const FiducialPose refused = tracker.Track(cv::Mat(10, 10, CV_8UC1, cv::Scalar(0)));
  EXPECT_EQ(refused.status, FiducialStatus::kInvalidImage);
  EXPECT_EQ(tracker.counters().whole_image_searches, whole_before);
  EXPECT_FALSE(tracker.NextSearchRegion().has_value());

  ASSERT_TRUE(tracker.Track(render::RenderImage(scene, camera, T_wc, {})).ok());
  EXPECT_TRUE(tracker.NextSearchRegion().has_value());
  tracker.Reset();
  EXPECT_FALSE(tracker.NextSearchRegion().has_value());
}

}  // namespace
}  // namespace radcal::fiducial
