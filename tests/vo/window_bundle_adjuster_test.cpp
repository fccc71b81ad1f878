#include "radcal/vo/window_bundle_adjuster.hpp"

#include <gtest/gtest.h>

#include <numbers>

#include "vo_test_support.hpp"

namespace radcal::vo {
namespace {

using testing::CameraAt;
using testing::Normalised;
using testing::RotationErrorRad;

constexpr double kFocalPx = 500.0;

struct WindowData {
  VoMap truth;
  VoMap perturbed;
};

// Keyframes moving sideways past 150 points; every keyframe sees every point. The first `exact`
// keyframes keep their true pose in the perturbed map; the rest are moved by ~1 cm / 0.5 deg, and
// every point by ~2 cm.
WindowData MakeWindow(int num_keyframes, int exact, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> unit(0.0, 1.0);
  WindowData data;
  const std::vector<Eigen::Vector3d> points = testing::PointsAhead(150, 2.0, 2.0, 6.0, &rng);
  for (int k = 0; k < num_keyframes; ++k) {
    Keyframe keyframe;
    keyframe.stamp = Timestamp(k);
    const double s = static_cast<double>(k);
    keyframe.T_cw = k == 0 ? geometry::SE3<double>::Identity()
                           : CameraAt({0.25 * s, 0.02 * s, 0.05 * s}, {0.0, 0.03 * s, 0.01 * s});
    for (std::size_t i = 0; i < points.size(); ++i) {
      keyframe.observations[i] = Normalised(keyframe.T_cw, points[i]);
    }
    data.truth.keyframes.push_back(keyframe);
  }
  for (std::size_t i = 0; i < points.size(); ++i) data.truth.points[i].p_w = points[i];
  data.perturbed = data.truth;
  for (int k = exact; k < num_keyframes; ++k) {
    geometry::SE3<double>& T = data.perturbed.keyframes[static_cast<std::size_t>(k)].T_cw;
    const Eigen::Vector3d dphi(unit(rng), unit(rng), unit(rng));
    T.R = geometry::ExpSO3<double>(0.005 * dphi) * T.R;
    T.t += 0.01 * Eigen::Vector3d(unit(rng), unit(rng), unit(rng));
  }
  for (auto& [id, point] : data.perturbed.points) {
    point.p_w += 0.02 * Eigen::Vector3d(unit(rng), unit(rng), unit(rng));
  }
  return data;
}

WindowBundleAdjustmentOptions Options() {
  WindowBundleAdjustmentOptions options;
  options.focal_px = kFocalPx;
  options.max_iterations = 30;
  return options;
}

TEST(AdjustWindow, RecoversPosesAndPointsWithTheTwoOldestKeyframesHeld) {
  WindowData data = MakeWindow(5, 2, 21);
  const std::optional<WindowBundleAdjustmentSummary> summary =
      AdjustWindow(Options(), &data.perturbed);
  ASSERT_TRUE(summary.has_value());
  EXPECT_EQ(summary->observations, 5U * 150U);
  EXPECT_EQ(summary->removed_observations, 0U);
  // Exact observations and a fully fixed gauge: the optimum is the truth, reached to the solver's
  // tolerances (function tolerance 1e-6 relative on a cost that starts at ~1e4 px^2).
  EXPECT_LT(summary->rms_px, 1e-3);
  for (std::size_t k = 0; k < 5; ++k) {
    const geometry::SE3<double>& T = data.perturbed.keyframes[k].T_cw;
    const geometry::SE3<double>& T_true = data.truth.keyframes[k].T_cw;
    if (k < 2) {
      EXPECT_EQ(T.R, T_true.R) << k;  // held: bit for bit
      EXPECT_EQ(T.t, T_true.t) << k;
    }
    EXPECT_LT(RotationErrorRad(T.R, T_true.R), 1e-5) << k;
    EXPECT_LT((T.t - T_true.t).norm(), 1e-5) << k;
  }
  for (const auto& [id, point] : data.perturbed.points) {
    EXPECT_LT((point.p_w - data.truth.points.at(id).p_w).norm(), 1e-4) << id;
  }
}

TEST(AdjustWindow, TwoKeyframesKeepAUnitBaseline) {
  WindowData data = MakeWindow(2, 1, 22);
  // The initialisation's convention: |t| = 1 between the two keyframes.
  const double length = data.truth.keyframes[1].T_cw.t.norm();
  for (VoMap* map : {&data.truth, &data.perturbed}) {
    map->keyframes[1].T_cw.t /= length;
    for (auto& [id, point] : map->points) point.p_w /= length;
  }
  data.perturbed.keyframes[1].T_cw.t.normalize();
  ASSERT_TRUE(AdjustWindow(Options(), &data.perturbed).has_value());
  const geometry::SE3<double>& T = data.perturbed.keyframes[1].T_cw;
  EXPECT_NEAR(T.t.norm(), 1.0, 1e-12);
  EXPECT_LT((T.t - data.truth.keyframes[1].T_cw.t).norm(), 1e-5);
  EXPECT_LT(RotationErrorRad(T.R, data.truth.keyframes[1].T_cw.R), 1e-5);
}

TEST(AdjustWindow, RemovesOutlierObservationsAndErasesPointsLeftWithOneView) {
  WindowData data = MakeWindow(3, 3, 23);
  // Point 7 observed 8 px off in keyframe 2, across the (nearly horizontal) epipolar lines so that
  // no depth explains it, and the other two views pin it. Point 9 seen only by
  // keyframes 1 and 2, 20 px off in keyframe 1: the two views cannot agree, at least one of them
  // is removed, and a point left with fewer than two views is erased.
  data.perturbed.keyframes[2].observations[7] += Eigen::Vector2d(0.0, 8.0 / kFocalPx);
  data.perturbed.keyframes[0].observations.erase(9);
  data.perturbed.keyframes[1].observations[9] += Eigen::Vector2d(0.0, 20.0 / kFocalPx);
  const std::optional<WindowBundleAdjustmentSummary> summary =
      AdjustWindow(Options(), &data.perturbed);
  ASSERT_TRUE(summary.has_value());
  EXPECT_GE(summary->removed_observations, 2U);
  EXPECT_LE(summary->removed_observations, 3U);
  EXPECT_EQ(summary->erased_points, 1U);
  EXPECT_FALSE(data.perturbed.keyframes[2].observations.contains(7));
  EXPECT_TRUE(data.perturbed.points.contains(7));
  EXPECT_FALSE(data.perturbed.points.contains(9));
  // The Huber loss kept the outliers from moving keyframe 2: the kept residuals are near zero.
  EXPECT_LT(summary->rms_px, 0.05);
}

TEST(AdjustWindow, RefusesAWindowWhoseHeldKeyframesSeeNothing) {
  WindowData data = MakeWindow(4, 4, 24);
  data.perturbed.keyframes[0].observations.clear();
  const VoMap before = data.perturbed;
  EXPECT_FALSE(AdjustWindow(Options(), &data.perturbed).has_value());
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(data.perturbed.keyframes[k].T_cw.t, before.keyframes[k].T_cw.t) << k;
  }
}

TEST(AdjustWindow, FailsWithoutPointsSeenTwice) {
  VoMap map;
  map.keyframes.resize(2);
  map.keyframes[1].T_cw.t = Eigen::Vector3d(1.0, 0.0, 0.0);
  map.keyframes[0].observations[1] = Eigen::Vector2d(0.0, 0.0);
  map.points[1].p_w = Eigen::Vector3d(0.0, 0.0, 3.0);
  EXPECT_FALSE(AdjustWindow(Options(), &map).has_value());
}

}  // namespace
}  // namespace radcal::vo
