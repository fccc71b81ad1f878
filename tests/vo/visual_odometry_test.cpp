#include "radcal/vo/visual_odometry.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <map>
#include <opencv2/core.hpp>

#include "rendered_sequence.hpp"
#include "vo_test_support.hpp"

namespace radcal::vo {
namespace {

using testing::AlignSim3;
using testing::RenderedSequence;

// Sanitizer builds run ~10x slower; they exercise the same code on a shorter sequence, and the
// accuracy figure of the issue (30 s) is checked in the normal build.
#ifdef RADCAL_VO_SHORT_SEQUENCES
constexpr double kAccuracySequenceS = 6.0;
#else
constexpr double kAccuracySequenceS = 30.0;
#endif

struct Track {
  std::vector<Eigen::Vector3d> estimated;
  std::vector<Eigen::Vector3d> truth;
};

double PathLength(const std::vector<Eigen::Vector3d>& positions) {
  double length = 0.0;
  for (std::size_t i = 1; i < positions.size(); ++i) {
    length += (positions[i] - positions[i - 1]).norm();
  }
  return length;
}

TEST(VisualOdometry, HandheldRoomSequenceIsAccurateAfterSimilarityAlignment) {
  RenderedSequence sequence(7, kAccuracySequenceS);
  VisualOdometry vo(sequence.camera, VoOptions{});
  std::map<int, Track> segments;
  std::size_t with_pose = 0;
  std::vector<double> rms_px;
  for (std::size_t i = 0; i < sequence.size(); ++i) {
    const VoFrameResult result = vo.ProcessFrame(sequence.Render(i), sequence.stamp(i));
    ASSERT_EQ(result.stamp, sequence.stamp(i));
    ASSERT_EQ(result.HasPose(), result.status == VoFrameStatus::kTracking);
    if (!result.HasPose()) {
      EXPECT_NE(result.reason, VoFrameReason::kNone);
      EXPECT_EQ(result.segment_id, -1);
      continue;
    }
    ++with_pose;
    rms_px.push_back(result.quality.reprojection_rms_px);
    segments[result.segment_id].estimated.push_back(result.T_wc->t);
    segments[result.segment_id].truth.push_back(sequence.T_sc(i).t);
  }
  // One segment: handheld motion in a textured room never loses tracking.
  ASSERT_EQ(segments.size(), 1U);
  EXPECT_EQ(vo.counters().tracking_losses, 0U);
  EXPECT_EQ(vo.counters().frames_rejected, 0U);
  // Initialisation waits for ~20 px of parallax: well under a second of handheld motion.
  EXPECT_GE(with_pose, sequence.size() - 30);

  const Track& track = segments.begin()->second;
  const double path_m = PathLength(track.truth);
  const testing::Sim3Alignment all = AlignSim3(track.estimated, track.truth);
  // Relative scale drift: the scale that aligns the last third against the first third.
  const std::size_t third = track.estimated.size() / 3;
  const auto slice = [&](const std::vector<Eigen::Vector3d>& v, std::size_t begin,
                         std::size_t end) {
    return std::vector<Eigen::Vector3d>(v.begin() + static_cast<std::ptrdiff_t>(begin),
                                        v.begin() + static_cast<std::ptrdiff_t>(end));
  };
  const double scale_first =
      AlignSim3(slice(track.estimated, 0, third), slice(track.truth, 0, third)).scale;
  const double scale_last =
      AlignSim3(slice(track.estimated, track.estimated.size() - third, track.estimated.size()),
                slice(track.truth, track.truth.size() - third, track.truth.size()))
          .scale;
  const double scale_drift = scale_last / scale_first - 1.0;
  std::sort(rms_px.begin(), rms_px.end());
  std::printf(
      "VO over %.1f s: %zu/%zu frames with a pose, %zu keyframes, path %.2f m, ATE RMS %.4f m "
      "(%.3f %% of path), scale drift first->last third %+.3f %%, median reprojection RMS %.3f "
      "px\n",
      kAccuracySequenceS, with_pose, sequence.size(), vo.counters().keyframes, path_m, all.ate_rms,
      100.0 * all.ate_rms / path_m, 100.0 * scale_drift, rms_px[rms_px.size() / 2]);
  RecordProperty("ate_rms_m", std::to_string(all.ate_rms));
  RecordProperty("path_m", std::to_string(path_m));
  RecordProperty("scale_drift", std::to_string(scale_drift));
  // The figure: ATE <= 1 % of the path length.
  EXPECT_LE(all.ate_rms, 0.01 * path_m);
  // Sub-pixel tracking on 2 gray levels of noise: KLT is good to ~0.1-0.3 px.
  EXPECT_LT(rms_px[rms_px.size() / 2], 0.5);
}

// A hand over the lens: dark frames with sensor noise (not constant, so they are not rejected as
// corrupt) for one second in the middle of the sequence.
cv::Mat OccludedFrame(const camera::CameraModel& camera, std::uint64_t seed) {
  cv::Mat frame(camera.height_px, camera.width_px, CV_8UC1);
  cv::RNG rng(seed);
  rng.fill(frame, cv::RNG::NORMAL, 30.0, 2.0);
  return frame;
}

TEST(VisualOdometry, OccludedStretchLosesTrackingAndStartsANewSegment) {
  RenderedSequence sequence(8, 8.0);
  VisualOdometry vo(sequence.camera, VoOptions{});
  const Timestamp blank_begin = sequence.stamp(0) + std::chrono::seconds(3);
  const Timestamp blank_end = sequence.stamp(0) + std::chrono::seconds(4);
  std::vector<VoFrameResult> results;
  for (std::size_t i = 0; i < sequence.size(); ++i) {
    const bool blank = sequence.stamp(i) >= blank_begin && sequence.stamp(i) < blank_end;
    const cv::Mat frame = blank ? OccludedFrame(sequence.camera, i) : sequence.Render(i);
    results.push_back(vo.ProcessFrame(frame, sequence.stamp(i)));
  }
  std::size_t lost = 0;
  std::optional<Timestamp> first_new_segment_pose;
  for (const VoFrameResult& result : results) {
    if (result.stamp < blank_begin) {
      // Before: one segment, id 0, tracked once initialised.
      if (result.HasPose()) {
        EXPECT_EQ(result.segment_id, 0);
      }
    } else if (result.stamp < blank_end) {
      // During: no pose is ever guessed.
      EXPECT_FALSE(result.HasPose());
    } else if (result.HasPose()) {
      EXPECT_EQ(result.segment_id, 1);  // a new scale segment, never the old id
      if (!first_new_segment_pose) first_new_segment_pose = result.stamp;
    }
    if (result.status == VoFrameStatus::kLost) {
      ++lost;
      EXPECT_TRUE(result.reason == VoFrameReason::kTooFewTracks ||
                  result.reason == VoFrameReason::kPnpFailed ||
                  result.reason == VoFrameReason::kTooFewInliers)
          << ToString(result.reason);
      EXPECT_GE(result.stamp, blank_begin);
    }
  }
  EXPECT_EQ(lost, 1U);
  EXPECT_EQ(vo.counters().tracking_losses, 1U);
  EXPECT_EQ(vo.counters().segments, 2U);
  ASSERT_TRUE(first_new_segment_pose.has_value());
  // Re-initialisation needs the parallax of a fresh reference: under a second of motion.
  EXPECT_LT(ToSeconds(*first_new_segment_pose - blank_end), 1.0);

  // The new segment is a trajectory in its own right.
  std::vector<Eigen::Vector3d> estimated;
  std::vector<Eigen::Vector3d> truth;
  for (std::size_t i = 0; i < results.size(); ++i) {
    if (results[i].segment_id != 1) continue;
    estimated.push_back(results[i].T_wc->t);
    truth.push_back(sequence.T_sc(i).t);
  }
  EXPECT_LE(AlignSim3(estimated, truth).ate_rms, 0.02 * PathLength(truth));
}

TEST(VisualOdometry, CorruptFramesAreCountedAndSkipped) {
  RenderedSequence sequence(9, 3.0);
  VisualOdometry vo(sequence.camera, VoOptions{});
  const cv::Mat black =
      cv::Mat::zeros(sequence.camera.height_px, sequence.camera.width_px, CV_8UC1);
  const cv::Mat small(240, 320, CV_8UC1, cv::Scalar(100));
  const cv::Mat colour(sequence.camera.height_px, sequence.camera.width_px, CV_8UC3,
                       cv::Scalar(10, 20, 30));
  std::size_t corrupt = 0;
  std::size_t with_pose = 0;
  for (std::size_t i = 0; i < sequence.size(); ++i) {
    const cv::Mat frame = sequence.Render(i);
    const VoFrameResult result = vo.ProcessFrame(frame, sequence.stamp(i));
    with_pose += result.HasPose() ? 1 : 0;
    EXPECT_NE(result.status, VoFrameStatus::kLost);
    EXPECT_NE(result.status, VoFrameStatus::kRejected);
    if (i % 10 != 5) continue;
    // Between two good frames: one bad frame of each kind, 1 ms later.
    const Timestamp bad_stamp = sequence.stamp(i) + std::chrono::milliseconds(1);
    const std::pair<cv::Mat, VoFrameReason> bad[] = {
        {cv::Mat(), VoFrameReason::kEmptyFrame},
        {small, VoFrameReason::kWrongSize},
        {colour, VoFrameReason::kWrongType},
        {black, VoFrameReason::kConstantFrame},
    };
    const auto& [bad_frame, reason] = bad[(i / 10) % 4];
    const VoFrameResult rejected = vo.ProcessFrame(bad_frame, bad_stamp);
    EXPECT_EQ(rejected.status, VoFrameStatus::kRejected);
    EXPECT_EQ(rejected.reason, reason) << ToString(rejected.reason);
    EXPECT_FALSE(rejected.HasPose());
    ++corrupt;
    // A repeated stamp is rejected too, even with a good image.
    const VoFrameResult repeated = vo.ProcessFrame(frame, sequence.stamp(i));
    EXPECT_EQ(repeated.reason, VoFrameReason::kNonMonotonicTime);
    ++corrupt;
  }
  EXPECT_EQ(vo.counters().frames_rejected, corrupt);
  EXPECT_EQ(vo.counters().frames, sequence.size() + corrupt);
  EXPECT_EQ(vo.counters().tracking_losses, 0U);
  EXPECT_EQ(vo.counters().segments, 1U);
  EXPECT_GE(with_pose, sequence.size() - 30);
}

}  // namespace
}  // namespace radcal::vo
