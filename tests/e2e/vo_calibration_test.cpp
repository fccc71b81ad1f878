// End to end, the way a user without a target calibrates: camera frames -> monocular visual
// odometry -> calibration against the radar, with no initial guess.
//
// The frames are rendered from the simulator's handheld trajectory inside a textured room, the
// radar frames are the simulator's, and a stretch of dark frames in the middle (a hand over the
// lens) makes the odometry lose tracking and start a second scale segment, so the calibration has
// to fit one scale per segment. The odometry picks its own scale per segment; the true one is the
// scale of the similarity that aligns the segment's positions to the true camera positions.
// Targets: twice the calibration work order's (0.3 deg, 2 cm, 2 ms, 0.5 % at 95 %), asserted on
// the single run: 0.6 deg, 4 cm, 4 ms, 1 %.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <map>
#include <numbers>
#include <opencv2/core.hpp>
#include <vector>

#include "radcal/calib/calibration_pipeline.hpp"
#include "radcal/geometry/so3.hpp"
#include "radcal/vo/visual_odometry.hpp"
#include "rendered_sequence.hpp"
#include "vo_test_support.hpp"

namespace radcal {
namespace {

// Sanitizer builds run ~10x slower and use a shorter sequence (the same code paths).
#ifdef RADCAL_E2E_SHORT_SEQUENCE
constexpr double kSequenceS = 12.0;
#else
constexpr double kSequenceS = 26.0;
#endif
constexpr double kDeg = std::numbers::pi / 180.0;

// Dark frames with sensor noise: the odometry cannot track them and re-initialises after.
cv::Mat OccludedFrame(const camera::CameraModel& camera, std::uint64_t seed) {
  cv::Mat frame(camera.height_px, camera.width_px, CV_8UC1);
  cv::RNG rng(seed);
  rng.fill(frame, cv::RNG::NORMAL, 30.0, 2.0);
  return frame;
}

struct SegmentTrack {
  std::vector<Eigen::Vector3d> estimated;  // VO positions, segment units
  std::vector<Eigen::Vector3d> truth;      // true camera positions in the scene frame [m]
};

TEST(VoCalibrationEndToEnd, RenderedFramesThroughOdometryCalibrateTheRig) {
  vo::testing::RenderedSequence sequence(11, kSequenceS);
  vo::VisualOdometry odometry(sequence.camera, vo::VoOptions{});
  const Timestamp blank_begin = sequence.stamp(0) + DurationFromSeconds(0.5 * kSequenceS - 0.5);
  const Timestamp blank_end = blank_begin + std::chrono::milliseconds(700);

  std::vector<StampedPose> poses;
  std::map<std::uint32_t, SegmentTrack> tracks;
  for (std::size_t i = 0; i < sequence.size(); ++i) {
    const Timestamp stamp = sequence.stamp(i);
    const bool blank = stamp >= blank_begin && stamp < blank_end;
    const cv::Mat frame = blank ? OccludedFrame(sequence.camera, i) : sequence.Render(i);
    const vo::VoFrameResult result = odometry.ProcessFrame(frame, stamp);
    if (!result.HasPose()) continue;
    StampedPose pose;
    pose.stamp = stamp;
    pose.q_world_body = Eigen::Quaterniond(result.T_wc->R).normalized();
    pose.p_world_body = result.T_wc->t;
    pose.segment = static_cast<std::uint32_t>(result.segment_id);
    poses.push_back(pose);
    tracks[pose.segment].estimated.push_back(result.T_wc->t);
    tracks[pose.segment].truth.push_back(sequence.T_sc(i).t);
  }
  ASSERT_EQ(tracks.size(), 2u) << "the occlusion should split the odometry in two segments";
  std::map<std::uint32_t, double> true_scales;
  for (const auto& [segment, track] : tracks) {
    const vo::testing::Sim3Alignment alignment =
        vo::testing::AlignSim3(track.estimated, track.truth);
    true_scales[segment] = alignment.scale;
    std::printf("segment %u: %zu poses, Sim(3) scale %.4f, ATE %.2f mm\n", segment,
                track.estimated.size(), alignment.scale, 1e3 * alignment.ate_rms);
  }

  calib::CalibrationOptions options;
  const calib::CalibrationReport report =
      calib::Calibrate(sequence.scenario.radar_frames, poses, options);
  const calib::CalibrationResult& r = report.result;
  ASSERT_EQ(r.status, calib::CalibrationStatus::kOk) << r.message;
  EXPECT_EQ(report.initial_guess_source, calib::InitialGuessSource::kClosedForm);
  EXPECT_EQ(r.counts.camera_segments_used, 2u);

  const sim::ScenarioTruth& truth = sequence.scenario.truth;
  const double rotation_error_rad =
      geometry::LogSO3<double>(r.parameters.T_cr.R * truth.T_cr.R.transpose()).norm();
  const double translation_error_m = (r.parameters.T_cr.t - truth.T_cr.t).norm();
  const double time_offset_error_s =
      std::abs(r.parameters.time_offset_s - ToSeconds(truth.time_offset));
  std::printf(
      "end to end over %.0f s: rot %.3f deg, t %.1f mm, tau %.2f ms (truth %.1f ms), %.2f s "
      "calibration\n",
      kSequenceS, rotation_error_rad / kDeg, 1e3 * translation_error_m, 1e3 * time_offset_error_s,
      1e3 * ToSeconds(truth.time_offset), r.solver.total_time_s);
  EXPECT_LE(rotation_error_rad, 0.6 * kDeg);
  EXPECT_LE(translation_error_m, 0.04);
  EXPECT_LE(time_offset_error_s, 0.004);
  ASSERT_EQ(r.parameters.segment_scales.size(), 2u);
  for (const calib::SegmentScale& estimate : r.parameters.segment_scales) {
    const double true_scale = true_scales.at(estimate.segment);
    const double relative_error = estimate.scale / true_scale - 1.0;
    std::printf("segment %u: scale %.4f vs Sim(3) %.4f (%+.3f %%)\n", estimate.segment,
                estimate.scale, true_scale, 100.0 * relative_error);
    EXPECT_LE(std::abs(relative_error), 0.01) << "segment " << estimate.segment;
  }
}

}  // namespace
}  // namespace radcal
