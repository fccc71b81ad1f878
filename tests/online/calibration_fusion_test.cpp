// CalibrationFusion: information adds, overlapping windows count their new share, held
// directions add nothing, the scale is the latest window's.
#include "radcal/online/calibration_fusion.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <vector>

#include "calibration_report_builder.hpp"

namespace radcal::online {
namespace {

using calib::HeldDirection;
using namespace std::chrono_literals;
using testing::EstimateOf;
using testing::kDeg;
using testing::MakeReport;
using testing::Mounting;
using testing::Moved;
using testing::NominalMounting;
using testing::WindowCovariance;
using testing::WindowSampler;
using testing::WithHeld;

CalibrationEstimate EstimateIn(const calib::CalibrationReport& report, Timestamp begin,
                               Timestamp end) {
  return EstimateFromReport(report, begin, end).value();
}

Timestamp Seconds(double s) {
  return Timestamp::FromSeconds(s);
}

// Two independent windows of equal covariance: the covariance halves, and the mean is midway, on
// the manifold: R = Exp(+d) R0 and Exp(-d) R0 fuse to R0.
TEST(CalibrationFusionTest, TwoEqualIndependentEstimatesHalveTheCovariance) {
  const Mounting truth = NominalMounting();
  Tangent d;
  d << 0.3 * kDeg, -0.2 * kDeg, 0.1 * kDeg, 0.004, -0.003, 0.002, 0.0004;
  CalibrationFusion fusion;
  EXPECT_TRUE(fusion.empty());
  EXPECT_DOUBLE_EQ(fusion.Add(EstimateOf(MakeReport(Moved(truth, d), WindowCovariance()), 0)), 1.0);
  EXPECT_DOUBLE_EQ(fusion.Add(EstimateOf(MakeReport(Moved(truth, -d), WindowCovariance()), 1)),
                   1.0);
  ASSERT_FALSE(fusion.empty());
  EXPECT_EQ(fusion.windows(), 2u);
  const CalibrationEstimate& fused = fusion.estimate();
  EXPECT_LE((fused.covariance - 0.5 * WindowCovariance()).norm(), 1e-9 * WindowCovariance().norm());
  CalibrationEstimate reference = fused;
  reference.T_cr.R = truth.R_cr;
  reference.T_cr.t = truth.t_cr;
  reference.time_offset_s = truth.tau_s;
  // Exp(d) R0 and Exp(-d) R0 are symmetric about R0 to second order in d: the residual of the
  // linearised mean is far below the window's stddev.
  EXPECT_LE(Minus(fused, reference).head<3>().norm(), 1e-3 * 0.1 * kDeg);
  EXPECT_LE(Minus(fused, reference).tail<4>().norm(), 1e-12);
  EXPECT_EQ(fused.window_begin, testing::WindowBegin(0));
  EXPECT_EQ(fused.window_end, testing::WindowEnd(1));
  EXPECT_EQ(fusion.covered(), 120s);
}

// Different covariances: the information-weighted mean, J = J_1 + J_2.
TEST(CalibrationFusionTest, IsTheInformationWeightedMean) {
  const Mounting truth = NominalMounting();
  const TangentMatrix P1 = WindowCovariance();
  const TangentMatrix P2 = 4.0 * WindowCovariance();
  Tangent d1;
  d1 << 0.1 * kDeg, 0.0, 0.0, 0.002, 0.0, 0.0, 0.0001;
  Tangent d2;
  d2 << -0.2 * kDeg, 0.05 * kDeg, 0.0, -0.004, 0.001, 0.0, -0.0002;
  CalibrationFusion fusion(EstimateOf(MakeReport(Moved(truth, d1), P1), 0));
  fusion.Add(EstimateOf(MakeReport(Moved(truth, d2), P2), 1));
  const TangentMatrix J = P1.inverse() + P2.inverse();
  EXPECT_LE((fusion.information() - J).norm(), 1e-9 * J.norm());
  EXPECT_LE((fusion.estimate().covariance - J.inverse()).norm(), 1e-9 * P1.norm());
  const Tangent expected = J.inverse() * (P1.inverse() * d1 + P2.inverse() * d2);
  CalibrationEstimate reference = fusion.estimate();
  reference.T_cr.R = truth.R_cr;
  reference.T_cr.t = truth.t_cr;
  reference.time_offset_s = truth.tau_s;
  const Tangent got = Minus(fusion.estimate(), reference);
  // Rotation to the linearisation's accuracy (second order in 0.2 deg), the rest exactly.
  EXPECT_LE((got.head<3>() - expected.head<3>()).norm(), 1e-3 * 0.1 * kDeg);
  EXPECT_LE((got.tail<4>() - expected.tail<4>()).norm(), 1e-12);
}

// Many windows of one mounting: the fused error shrinks like 1 / sqrt(n) and stays within the
// fused covariance.
TEST(CalibrationFusionTest, ImprovesTheLongerTheMountingHolds) {
  const Mounting truth = NominalMounting();
  WindowSampler sampler(WindowCovariance(), 7);
  CalibrationFusion fusion;
  const int n = 100;
  for (int i = 0; i < n; ++i) {
    fusion.Add(EstimateOf(MakeReport(sampler.Draw(truth), WindowCovariance()), i));
  }
  EXPECT_LE((fusion.estimate().covariance - WindowCovariance() / n).norm(),
            1e-6 * WindowCovariance().norm());
  CalibrationEstimate reference = fusion.estimate();
  reference.T_cr.R = truth.R_cr;
  reference.T_cr.t = truth.t_cr;
  reference.time_offset_s = truth.tau_s;
  const Tangent e = Minus(fusion.estimate(), reference);
  const double nees = e.dot(fusion.estimate().covariance.inverse() * e);
  EXPECT_LT(nees, 24.3);  // chi-square(7) at 0.999
}

// Sliding windows: a window that shares half of its span with the fused ones adds half its
// information; one inside them adds nothing.
TEST(CalibrationFusionTest, OverlappingWindowsCountLess) {
  const calib::CalibrationReport report = MakeReport(NominalMounting(), WindowCovariance());
  const TangentMatrix J1 = WindowCovariance().inverse();
  CalibrationFusion fusion(EstimateIn(report, Seconds(0), Seconds(60)));
  EXPECT_NEAR(fusion.Add(EstimateIn(report, Seconds(30), Seconds(90))), 0.5, 1e-12);
  EXPECT_LE((fusion.information() - 1.5 * J1).norm(), 1e-9 * J1.norm());
  EXPECT_DOUBLE_EQ(fusion.Add(EstimateIn(report, Seconds(10), Seconds(70))), 0.0);
  EXPECT_LE((fusion.information() - 1.5 * J1).norm(), 1e-9 * J1.norm());
  EXPECT_EQ(fusion.windows(), 3u);
  // After a gap: [120, 180] is new; [80, 140] has 30 of its 60 s new ([90, 120]).
  EXPECT_DOUBLE_EQ(fusion.Add(EstimateIn(report, Seconds(120), Seconds(180))), 1.0);
  EXPECT_NEAR(fusion.Add(EstimateIn(report, Seconds(80), Seconds(140))), 0.5, 1e-12);
  EXPECT_LE((fusion.information() - 3.0 * J1).norm(), 1e-9 * J1.norm());
  EXPECT_EQ(fusion.covered(), 180s);
}

TEST(CalibrationFusionTest, NewFractionOfAWindow) {
  const std::vector<std::pair<Timestamp, Timestamp>> covered = {{Seconds(0), Seconds(10)},
                                                                {Seconds(20), Seconds(30)}};
  EXPECT_DOUBLE_EQ(NewFraction(Seconds(10), Seconds(20), covered), 1.0);
  EXPECT_NEAR(NewFraction(Seconds(5), Seconds(25), covered), 0.5, 1e-12);
  EXPECT_DOUBLE_EQ(NewFraction(Seconds(21), Seconds(29), covered), 0.0);
  EXPECT_NEAR(NewFraction(Seconds(25), Seconds(35), covered), 0.5, 1e-12);
  EXPECT_DOUBLE_EQ(NewFraction(Seconds(40), Seconds(50), {}), 1.0);
  // A window of zero length: inside or outside.
  EXPECT_DOUBLE_EQ(NewFraction(Seconds(5), Seconds(5), covered), 0.0);
  EXPECT_DOUBLE_EQ(NewFraction(Seconds(15), Seconds(15), covered), 1.0);
}

// A window that held rotation about z and translation along y at a (wrong) prior value adds no
// information there and does not move the fused value along them; across them it counts in full.
TEST(CalibrationFusionTest, HeldDirectionsAddNothing) {
  const Mounting truth = NominalMounting();
  CalibrationFusion fusion(EstimateOf(MakeReport(truth, WindowCovariance()), 0));
  const CalibrationEstimate before = fusion.estimate();
  const std::vector<HeldDirection> held = {
      {HeldDirection::Kind::kRotation, Eigen::Vector3d::UnitZ()},
      {HeldDirection::Kind::kTranslation, Eigen::Vector3d::UnitY()}};
  // The prior is 5 deg and 10 cm off along the held directions (offset 0.087 rad / m).
  const calib::CalibrationReport held_report =
      WithHeld(MakeReport(truth, WindowCovariance()), held, 30 * kDeg, 0.1, 5 * kDeg);
  fusion.Add(EstimateOf(held_report, 1));
  const CalibrationEstimate& after = fusion.estimate();
  Tangent rot_z = Tangent::Zero();
  rot_z[2] = 1.0;
  Tangent t_y = Tangent::Zero();
  t_y[4] = 1.0;
  const TangentMatrix J_before = before.Information();
  EXPECT_NEAR(rot_z.dot(fusion.information() * rot_z), rot_z.dot(J_before * rot_z),
              1e-9 * rot_z.dot(J_before * rot_z));
  EXPECT_NEAR(t_y.dot(fusion.information() * t_y), t_y.dot(J_before * t_y),
              1e-9 * t_y.dot(J_before * t_y));
  // The prior's wrong value does not pull the fused one (the window agrees with it elsewhere).
  EXPECT_LE(Minus(after, before).norm(), 1e-12);
  // Across the held directions the information doubled.
  Tangent rot_x = Tangent::Zero();
  rot_x[0] = 1.0;
  EXPECT_GT(rot_x.dot(fusion.information() * rot_x), 1.5 * rot_x.dot(J_before * rot_x));
  EXPECT_EQ(after.IdentifiedSize(), 7);
  EXPECT_TRUE(after.held_directions.empty());
}

// Every window held the same directions: the fused estimate does not identify them either, and
// keeps the first window's value and prior variance there.
TEST(CalibrationFusionTest, DirectionsNoWindowIdentifiedKeepThePrior) {
  const Mounting truth = NominalMounting();
  const std::vector<HeldDirection> held = {
      {HeldDirection::Kind::kRotation, Eigen::Vector3d::UnitZ()}};
  WindowSampler sampler(WindowCovariance(), 3);
  CalibrationFusion fusion;
  for (int i = 0; i < 10; ++i) {
    fusion.Add(EstimateOf(
        WithHeld(MakeReport(sampler.Draw(truth), WindowCovariance()), held, 30 * kDeg, 0.1, 0.0),
        i));
  }
  const CalibrationEstimate& fused = fusion.estimate();
  EXPECT_EQ(fused.IdentifiedSize(), 6);
  ASSERT_EQ(fused.held_directions.size(), 1u);
  EXPECT_NEAR(fused.covariance(2, 2), std::pow(30 * kDeg, 2), 1e-12);
  EXPECT_NEAR(fused.covariance(0, 0), WindowCovariance()(0, 0) / 10,
              1e-6 * WindowCovariance()(0, 0));
}

// The scale belongs to the egomotion source: the fused estimate carries the latest window's.
TEST(CalibrationFusionTest, ScaleIsTheLatestWindowsUnfused) {
  const Mounting truth = NominalMounting();
  CalibrationFusion fusion(EstimateOf(MakeReport(truth, WindowCovariance(), 1.0, 0.5, 1e-4), 0));
  fusion.Add(EstimateOf(MakeReport(truth, WindowCovariance(), 1.0, 0.9, 4e-4), 1));
  EXPECT_TRUE(fusion.estimate().scale_estimated);
  EXPECT_DOUBLE_EQ(fusion.estimate().scale, 0.9);
  EXPECT_DOUBLE_EQ(fusion.estimate().scale_variance, 4e-4);
  fusion.Add(EstimateOf(MakeReport(truth, WindowCovariance()), 2));
  EXPECT_FALSE(fusion.estimate().scale_estimated);
  EXPECT_DOUBLE_EQ(fusion.estimate().scale, 1.0);
}

}  // namespace
}  // namespace radcal::online
