// Calibration against camera poses in several scale segments (monocular odometry after tracking
// losses): one trajectory and one scale per segment, T_cr and tau shared. A simulated trajectory is
// cut into pieces, each in its own random world frame and scale; the shared extrinsic, the offset
// and every segment's scale must come back within 4 reported sigma and the batch tests' absolute
// limits, from a perturbed guess (CalibrateBatch) and from nothing (Calibrate).
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include "batch_test_support.hpp"
#include "radcal/calib/batch_calibrator.hpp"
#include "radcal/calib/calibration_pipeline.hpp"
#include "radcal/calib/camera_segment.hpp"
#include "segment_test_support.hpp"

namespace radcal::calib {
namespace {

using sim::TrajectoryProfile;
using testing::CutIntoSegments;
using testing::MakeScenarioOptions;
using testing::Perturb;
using testing::Piece;
using testing::Truth;

constexpr double kDeg = std::numbers::pi / 180.0;

// Three pieces of a 30 s window with 0.5 s gaps (tracking lost), lengths divided by 1, 2.5 and
// 0.4: the second segment's scale is 2.5 x the input's, the third's 0.4 x.
const std::vector<Piece> kThreePieces = {
    {0.0, 11.0, 0, 1.0}, {11.5, 20.0, 1, 2.5}, {20.5, 30.0, 2, 0.4}};

struct SegmentedScenario {
  sim::Scenario scenario;
  std::vector<StampedPose> poses;
  CalibrationParameters truth;  // scale: the first piece's; segment_scales: every piece's
};

SegmentedScenario MakeSegmented(std::uint64_t seed, bool metric, const std::vector<Piece>& pieces) {
  SegmentedScenario out{
      sim::GenerateScenario(MakeScenarioOptions(TrajectoryProfile::kHandheld, seed, metric)),
      {},
      {}};
  out.poses = CutIntoSegments(out.scenario.camera_poses, pieces, seed + 500);
  out.truth = Truth(out.scenario);
  for (const Piece& piece : pieces) {
    out.truth.segment_scales.push_back({piece.id, out.truth.scale * piece.length_factor});
  }
  out.truth.scale = out.truth.segment_scales.front().scale;
  return out;
}

// The kept segments' scales in the result's order, matched to the truth by id.
void ExpectAccurate(const CalibrationResult& r, const CalibrationParameters& truth,
                    const std::string& label) {
  ASSERT_EQ(r.status, CalibrationStatus::kOk) << label << ": " << r.message;
  ASSERT_TRUE(r.has_covariance) << label;
  const bool with_scale = r.parameter_names.size() > 7;
  Eigen::VectorXd e(static_cast<Eigen::Index>(r.parameter_names.size()));
  e.head<7>() = testing::Error(r, truth, false);
  if (with_scale) {
    ASSERT_EQ(r.parameter_names.size(), 7 + r.parameters.segment_scales.size()) << label;
    for (std::size_t k = 0; k < r.parameters.segment_scales.size(); ++k) {
      const SegmentScale& estimate = r.parameters.segment_scales[k];
      const std::optional<double> true_scale = truth.ScaleOf(estimate.segment);
      ASSERT_TRUE(true_scale.has_value()) << label << ": segment " << estimate.segment;
      const Eigen::Index i = 7 + static_cast<Eigen::Index>(k);
      e[i] = estimate.scale - *true_scale;
      EXPECT_LE(std::abs(e[i]) / *true_scale, 0.01) << label << ": " << r.parameter_names[k + 7];
      std::printf("%s: %s %.4f (truth %.4f, stddev %.2g)\n", label.c_str(),
                  r.parameter_names[k + 7].c_str(), estimate.scale, *true_scale, r.stddev[i]);
    }
  }
  for (Eigen::Index i = 0; i < e.size(); ++i) {
    EXPECT_LE(std::abs(e[i]), 4.0 * r.stddev[i])
        << label << ": " << r.parameter_names[static_cast<std::size_t>(i)] << " error " << e[i]
        << " stddev " << r.stddev[i];
  }
  EXPECT_LE(e.head<3>().norm(), 0.5 * kDeg) << label;
  EXPECT_LE(e.segment<3>(3).norm(), 0.03) << label;
  EXPECT_LE(std::abs(e[6]), 0.003) << label;
  std::printf("%s: rot %.3f deg, t %.1f mm, tau %.2f ms, smallest normalised sv %.3g, %.2f s\n",
              label.c_str(), e.head<3>().norm() / kDeg, 1e3 * e.segment<3>(3).norm(), 1e3 * e[6],
              r.identifiability.smallest_singular_value, r.solver.total_time_s);
}

CalibrationParameters PerturbedGuess(const CalibrationParameters& truth, std::uint64_t seed) {
  CalibrationParameters guess = Perturb(truth, seed, 3.0 * kDeg, 0.03, 0.005, 0.0);
  guess.segment_scales.clear();
  double sign = 1.0;
  for (const SegmentScale& entry : truth.segment_scales) {
    guess.segment_scales.push_back({entry.segment, entry.scale * (1.0 + 0.03 * sign)});
    sign = -sign;
  }
  guess.scale = guess.segment_scales.front().scale;
  return guess;
}

TEST(SegmentedCalibrationTest, ThreeSegmentsShareTheExtrinsicAndKeepTheirScales) {
  const SegmentedScenario s = MakeSegmented(31, false, kThreePieces);
  BatchCalibrationOptions options;
  const CalibrationResult r =
      CalibrateBatch(s.scenario.radar_frames, s.poses, PerturbedGuess(s.truth, 1031), options);
  ExpectAccurate(r, s.truth, "three segments, batch");
  EXPECT_EQ(r.parameter_names,
            (std::vector<std::string>{"rot_x", "rot_y", "rot_z", "t_x", "t_y", "t_z", "tau",
                                      "scale_0", "scale_1", "scale_2"}));
  EXPECT_EQ(r.identifiability.parameter_names, r.parameter_names);
  ASSERT_EQ(r.parameters.segment_scales.size(), 3u);
  EXPECT_EQ(r.parameters.scale, r.parameters.segment_scales.front().scale);
  EXPECT_EQ(r.counts.camera_segments_total, 3u);
  EXPECT_EQ(r.counts.camera_segments_used, 3u);
  EXPECT_EQ(r.counts.camera_segments_dropped, 0u);
  EXPECT_EQ(r.counts.camera_poses_rejected, 0u);
  // Each 0.5 s gap plus the 0.25 s window on either side and the splines' end margins: at 20 Hz at
  // least 20 frames per gap cannot be placed in one segment.
  EXPECT_GE(r.counts.radar_frames_between_segments, 40u);
  EXPECT_LE(r.counts.radar_frames_between_segments, r.counts.radar_frames_rejected);
}

TEST(SegmentedCalibrationTest, MetricSegmentsFixEveryScaleToOne) {
  std::vector<Piece> rigid = kThreePieces;
  for (Piece& piece : rigid) piece.length_factor = 1.0;
  const SegmentedScenario s = MakeSegmented(32, true, rigid);
  BatchCalibrationOptions options;
  options.metric = true;
  const CalibrationResult r =
      CalibrateBatch(s.scenario.radar_frames, s.poses, PerturbedGuess(s.truth, 1032), options);
  ExpectAccurate(r, s.truth, "three metric segments, batch");
  EXPECT_EQ(r.parameter_names.size(), 7u);
  ASSERT_EQ(r.parameters.segment_scales.size(), 3u);
  for (const SegmentScale& entry : r.parameters.segment_scales) EXPECT_EQ(entry.scale, 1.0);
}

TEST(SegmentedCalibrationTest, PipelineNeedsNoGuessForSegments) {
  const SegmentedScenario s = MakeSegmented(33, false, kThreePieces);
  CalibrationOptions options;
  std::vector<std::string> progress;
  options.progress = [&progress](std::string_view line) { progress.emplace_back(line); };
  const CalibrationReport report = Calibrate(s.scenario.radar_frames, s.poses, options);
  ASSERT_TRUE(report.closed_form.has_value()) << report.closed_form_error;
  EXPECT_EQ(report.initial_guess_source, InitialGuessSource::kClosedForm);
  // The closed form ran on the longest segment (0, 11 s); the others started from the 1-D fit,
  // which with the closed form's extrinsic is already within a few percent.
  ASSERT_EQ(report.initial_guess.segment_scales.size(), 3u);
  EXPECT_EQ(report.initial_guess.segment_scales[0].segment, 0u);
  EXPECT_EQ(report.initial_guess.segment_scales[0].scale, report.closed_form->scale);
  for (const SegmentScale& start : report.initial_guess.segment_scales) {
    EXPECT_NEAR(start.scale / *s.truth.ScaleOf(start.segment), 1.0, 0.05) << start.segment;
  }
  // The first line is the Doppler noise; the closed form's comes next.
  ASSERT_GE(progress.size(), 2u);
  EXPECT_NE(progress[1].find("(camera segment 0, the longest of 3)"), std::string::npos)
      << progress[1];
  ExpectAccurate(report.result, s.truth, "three segments, pipeline");
}

// A 0.6 s piece cannot carry a spline with a +-0.25 s offset window (0.9 s needed): it is dropped
// and counted, the other two are calibrated, and the names follow the segment ids.
TEST(SegmentedCalibrationTest, TooShortSegmentIsDroppedAndCounted) {
  const std::vector<Piece> pieces = {
      {0.0, 14.0, 0, 1.0}, {14.2, 14.8, 1, 3.0}, {15.0, 30.0, 2, 0.5}};
  const SegmentedScenario s = MakeSegmented(34, false, pieces);
  const CalibrationResult r =
      CalibrateBatch(s.scenario.radar_frames, s.poses, PerturbedGuess(s.truth, 1034));
  ExpectAccurate(r, s.truth, "short middle segment");
  EXPECT_EQ(r.counts.camera_segments_total, 3u);
  EXPECT_EQ(r.counts.camera_segments_used, 2u);
  EXPECT_EQ(r.counts.camera_segments_dropped, 1u);
  std::size_t short_poses = 0;
  for (const StampedPose& pose : s.poses) short_poses += pose.segment == 1 ? 1 : 0;
  EXPECT_EQ(r.counts.camera_poses_rejected, short_poses);
  EXPECT_EQ(r.counts.camera_poses_used, s.poses.size() - short_poses);
  EXPECT_EQ(r.parameter_names.back(), "scale_2");
  EXPECT_EQ(r.parameter_names[7], "scale_0");
  EXPECT_FALSE(r.parameters.ScaleOf(1).has_value());

  // Only short segments: nothing left to calibrate, and the message says why.
  std::vector<StampedPose> only_short;
  for (const StampedPose& pose : s.poses) {
    if (pose.segment == 1) only_short.push_back(pose);
  }
  only_short.insert(only_short.end(), s.poses.end() - 10, s.poses.end());
  const CalibrationResult none =
      CalibrateBatch(s.scenario.radar_frames, only_short, PerturbedGuess(s.truth, 1034));
  EXPECT_EQ(none.status, CalibrationStatus::kFailed);
  EXPECT_NE(none.message.find("no camera segment is long enough"), std::string::npos)
      << none.message;
  EXPECT_EQ(none.counts.camera_segments_dropped, 2u);
}

TEST(SegmentedCalibrationTest, OverlappingOrInterleavedSegmentsAreRejected) {
  const SegmentedScenario s = MakeSegmented(35, false, kThreePieces);
  // Segment 1 starts 0.2 s before segment 0 ends.
  const std::vector<Piece> overlapping = {{0.0, 15.0, 0, 1.0}, {14.8, 30.0, 1, 2.0}};
  const std::vector<StampedPose> poses = CutIntoSegments(s.scenario.camera_poses, overlapping, 77);
  const CalibrationResult r = CalibrateBatch(s.scenario.radar_frames, poses, s.truth);
  EXPECT_EQ(r.status, CalibrationStatus::kFailed);
  EXPECT_NE(r.message.find("camera segments 0 ("), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("overlap in time"), std::string::npos) << r.message;
  EXPECT_FALSE(r.has_covariance);
  const CalibrationReport report = Calibrate(s.scenario.radar_frames, poses, CalibrationOptions{});
  EXPECT_EQ(report.result.status, CalibrationStatus::kFailed);
  EXPECT_NE(report.result.message.find("overlap in time"), std::string::npos);

  // 0, 1, 0: a segment that resumes is not one run.
  std::vector<StampedPose> interleaved = s.scenario.camera_poses;
  for (std::size_t i = 100; i < 200; ++i) interleaved[i].segment = 1;
  const Result<std::vector<CameraSegment>> split = SplitCameraSegments(interleaved);
  ASSERT_FALSE(split.ok());
  EXPECT_EQ(split.error().message,
            "camera pose 200: segment 0 resumes after segment 1; each segment must be one "
            "contiguous run of poses");
}

TEST(SegmentedCalibrationTest, SplitSortsSegmentsByTime) {
  const SegmentedScenario s = MakeSegmented(36, false, kThreePieces);
  // The same poses with the last piece first in the input: segments need not arrive in order.
  std::vector<StampedPose> reordered;
  for (const StampedPose& pose : s.poses) {
    if (pose.segment == 2) reordered.push_back(pose);
  }
  for (const StampedPose& pose : s.poses) {
    if (pose.segment != 2) reordered.push_back(pose);
  }
  const Result<std::vector<CameraSegment>> split = SplitCameraSegments(reordered);
  ASSERT_TRUE(split.ok()) << split.error().message;
  ASSERT_EQ(split->size(), 3u);
  EXPECT_EQ((*split)[0].id, 0u);
  EXPECT_EQ((*split)[1].id, 1u);
  EXPECT_EQ((*split)[2].id, 2u);
  EXPECT_EQ((*split)[2].begin, 0u);
  std::size_t total = 0;
  for (const CameraSegment& segment : *split) {
    total += segment.size();
    for (const StampedPose& pose : segment.Poses(reordered)) EXPECT_EQ(pose.segment, segment.id);
  }
  EXPECT_EQ(total, reordered.size());
}

}  // namespace
}  // namespace radcal::calib
