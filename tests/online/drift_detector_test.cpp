// DriftDetector: no false alarms from the reference's own noise, a knock confirmed at its second
// window, a slow creep found by accumulation, held directions never counted.
#include "radcal/online/drift_detector.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <vector>

#include "calibration_report_builder.hpp"
#include "radcal/online/calibration_fusion.hpp"

namespace radcal::online {
namespace {

using calib::HeldDirection;
using testing::EstimateOf;
using testing::kDeg;
using testing::MakeReport;
using testing::Mounting;
using testing::Moved;
using testing::NominalMounting;
using testing::WindowCovariance;
using testing::WindowSampler;
using testing::WithHeld;

// What a stream of windows did: per window the detector's decision; consistent windows are fused
// into the reference as the supervisor does, and confirmed drift restarts the reference from the
// candidate.
struct StreamResult {
  std::vector<DriftDecision> decisions;
  int suspicions = 0;     // windows that differed
  int confirmations = 0;  // confirmed drifts
  int first_confirmed = -1;
};

StreamResult RunStream(const DriftDetectorOptions& options, int first_window, int windows,
                       const std::function<calib::CalibrationReport(int)>& window_report,
                       CalibrationFusion* reference) {
  DriftDetector detector(options);
  StreamResult result;
  for (int i = first_window; i < first_window + windows; ++i) {
    const CalibrationEstimate window = EstimateOf(window_report(i), i);
    const DriftUpdate update = detector.Update(window, reference->estimate());
    result.decisions.push_back(update.decision);
    if (update.test.differs) ++result.suspicions;
    switch (update.decision) {
      case DriftDecision::kConsistent:
      case DriftDecision::kCleared:
        reference->Add(window);
        break;
      case DriftDecision::kSuspected:
        break;
      case DriftDecision::kConfirmed:
        ++result.confirmations;
        if (result.first_confirmed < 0) result.first_confirmed = i;
        *reference = detector.candidate();
        detector.Reset();
        break;
    }
  }
  return result;
}

// A reference fused from `windows` windows of `truth`.
CalibrationFusion Reference(const Mounting& truth, int windows, std::uint64_t seed) {
  WindowSampler sampler(WindowCovariance(), seed);
  CalibrationFusion fusion;
  for (int i = 0; i < windows; ++i) {
    fusion.Add(EstimateOf(MakeReport(sampler.Draw(truth), WindowCovariance()), i));
  }
  return fusion;
}

TEST(DriftDetectorTest, SameEstimateIsConsistent) {
  const CalibrationEstimate a = EstimateOf(MakeReport(NominalMounting(), WindowCovariance()), 0);
  const DriftTest test = DriftDetector().Compare(a, a);
  EXPECT_EQ(test.degrees_of_freedom, 7);
  EXPECT_NEAR(test.chi_square, 0.0, 1e-20);
  EXPECT_NEAR(test.threshold, 24.322, 1e-3);
  EXPECT_FALSE(test.differs);
  EXPECT_NE(test.Describe().find("consistent"), std::string::npos) << test.Describe();
}

// 1000 windows drawn from the mounting the reference was fused from, with its own noise. The
// chi-square test alone (floors 0) is passed by chance at the rate 1 - p; with the floors of the
// defaults nothing differs at all, and nothing is ever confirmed.
TEST(DriftDetectorTest, NoFalseAlarmFromTheReferencesOwnNoise) {
  const Mounting truth = NominalMounting();
  WindowSampler sampler(WindowCovariance(), 11);
  const auto draw = [&](int) { return MakeReport(sampler.Draw(truth), WindowCovariance()); };

  CalibrationFusion defaults_reference = Reference(truth, 5, 1);
  const StreamResult defaults =
      RunStream(DriftDetectorOptions(), 5, 1000, draw, &defaults_reference);
  EXPECT_EQ(defaults.confirmations, 0);
  // The floors (0.5 deg, 2 cm, 5 ms) are 5, 4 and 10 window sigmas: 1000 windows at p = 0.999
  // give at most about one chance suspicion.
  EXPECT_LE(defaults.suspicions, 2);

  DriftDetectorOptions chi_square_only;
  chi_square_only.significance = 0.99;
  chi_square_only.min_rotation_rad = 0.0;
  chi_square_only.min_translation_m = 0.0;
  chi_square_only.min_time_offset_s = 0.0;
  chi_square_only.confirmations = 3;
  CalibrationFusion chi_square_reference = Reference(truth, 5, 2);
  const StreamResult chi_square = RunStream(chi_square_only, 5, 1000, draw, &chi_square_reference);
  std::printf("1000 windows: %d differ with the defaults, %d by chi-square alone at p = 0.99\n",
              defaults.suspicions, chi_square.suspicions);
  // Binomial(1000, 0.01): mean 10, stddev 3.1.
  EXPECT_GE(chi_square.suspicions, 2);
  EXPECT_LE(chi_square.suspicions, 22);
  EXPECT_EQ(chi_square.confirmations, 0);
}

// A knock of 2 deg and 5 cm: the first window after it is suspected, the second confirms, and the
// candidate is near the knocked mounting.
TEST(DriftDetectorTest, KnockIsConfirmedAtTheSecondWindow) {
  const Mounting truth = NominalMounting();
  Tangent knock = Tangent::Zero();
  knock.head<3>() = 2 * kDeg * Eigen::Vector3d(1.0, 1.0, 0.0).normalized();
  knock.segment<3>(3) = Eigen::Vector3d(0.03, 0.0, 0.04);
  const Mounting knocked = Moved(truth, knock);
  CalibrationFusion reference = Reference(truth, 20, 5);
  const CalibrationEstimate before = reference.estimate();
  WindowSampler sampler(WindowCovariance(), 21);
  DriftDetector detector;
  const DriftUpdate first = detector.Update(
      EstimateOf(MakeReport(sampler.Draw(knocked), WindowCovariance()), 20), reference.estimate());
  EXPECT_EQ(first.decision, DriftDecision::kSuspected) << first.test.Describe();
  EXPECT_EQ(first.suspects, 1);
  EXPECT_NEAR(first.test.rotation_rad, 2 * kDeg, 0.3 * kDeg);
  EXPECT_NEAR(first.test.translation_m, 0.05, 0.01);
  const DriftUpdate second = detector.Update(
      EstimateOf(MakeReport(sampler.Draw(knocked), WindowCovariance()), 21), reference.estimate());
  EXPECT_EQ(second.decision, DriftDecision::kConfirmed) << second.test.Describe();
  EXPECT_EQ(second.suspects, 2);
  ASSERT_FALSE(detector.candidate().empty());
  CalibrationEstimate knocked_estimate = detector.candidate().estimate();
  knocked_estimate.T_cr.R = knocked.R_cr;
  knocked_estimate.T_cr.t = knocked.t_cr;
  knocked_estimate.time_offset_s = knocked.tau_s;
  const Tangent e = Minus(detector.candidate().estimate(), knocked_estimate);
  EXPECT_LT(e.dot(detector.candidate().estimate().covariance.inverse() * e), 24.3);
  // The detector does not touch the reference.
  EXPECT_LE(Minus(reference.estimate(), before).norm(), 1e-15);
}

// One bad window between good ones is suspected and cleared, never confirmed; two differing
// windows that disagree with each other restart the suspicion instead of confirming.
TEST(DriftDetectorTest, OnlyAgreeingDifferingWindowsConfirm) {
  const Mounting truth = NominalMounting();
  CalibrationFusion reference = Reference(truth, 20, 6);
  Tangent up = Tangent::Zero();
  up[0] = 2 * kDeg;
  DriftDetector detector;
  const auto window = [&](const Mounting& m, int i) {
    return EstimateOf(MakeReport(m, WindowCovariance()), i);
  };
  EXPECT_EQ(detector.Update(window(Moved(truth, up), 20), reference.estimate()).decision,
            DriftDecision::kSuspected);
  EXPECT_EQ(detector.Update(window(truth, 21), reference.estimate()).decision,
            DriftDecision::kCleared);
  EXPECT_EQ(detector.suspects(), 0);
  EXPECT_TRUE(detector.candidate().empty());
  EXPECT_EQ(detector.Update(window(Moved(truth, up), 22), reference.estimate()).decision,
            DriftDecision::kSuspected);
  const DriftUpdate opposite = detector.Update(window(Moved(truth, -up), 23), reference.estimate());
  EXPECT_EQ(opposite.decision, DriftDecision::kSuspected);
  EXPECT_EQ(opposite.suspects, 1);
  EXPECT_EQ(detector.Update(window(Moved(truth, -up), 24), reference.estimate()).decision,
            DriftDecision::kConfirmed);
}

// A creep of 0.05 deg per window: each window differs from the one before by a quarter of its
// noise, but the reference, fused from every consistent window, lags behind until the difference
// crosses the threshold and the 0.5 deg floor.
TEST(DriftDetectorTest, SlowCreepIsDetectedByAccumulation) {
  const Mounting truth = NominalMounting();
  const Eigen::Vector3d axis = Eigen::Vector3d(0.3, -1.0, 0.2).normalized();
  WindowSampler sampler(WindowCovariance(), 31);
  const auto creeping = [&](int i) {
    Tangent creep = Tangent::Zero();
    creep.head<3>() = (0.05 * kDeg * (i - 10)) * axis;
    return MakeReport(sampler.Draw(i < 10 ? truth : Moved(truth, creep)), WindowCovariance());
  };
  CalibrationFusion reference = Reference(truth, 10, 7);
  const StreamResult result = RunStream(DriftDetectorOptions(), 10, 200, creeping, &reference);
  ASSERT_GE(result.first_confirmed, 0) << "the creep was never detected";
  const double creep_deg = 0.05 * (result.first_confirmed - 10);
  std::printf("creep confirmed at %.2f deg (window %d of the creep)\n", creep_deg,
              result.first_confirmed - 10);
  // Not before the creep exceeds the floor, and not long after the lag of the reference does.
  EXPECT_GE(creep_deg, 0.5);
  EXPECT_LE(creep_deg, 3.0);
}

// Windows that hold rotation about z and translation along y at a prior 10 deg and 20 cm off
// never differ from a reference that identified everything, nor from one that held the same.
TEST(DriftDetectorTest, HeldDirectionsNeverTrigger) {
  const Mounting truth = NominalMounting();
  const std::vector<HeldDirection> held = {
      {HeldDirection::Kind::kRotation, Eigen::Vector3d::UnitZ()},
      {HeldDirection::Kind::kTranslation, Eigen::Vector3d::UnitY()}};
  WindowSampler sampler(WindowCovariance(), 41);
  // The prior's offset is 10 deg along the rotation axis and 0.1745 m along the translation.
  const auto held_window = [&](int) {
    return WithHeld(MakeReport(sampler.Draw(truth), WindowCovariance()), held, 30 * kDeg, 0.1,
                    10 * kDeg);
  };
  CalibrationFusion full_reference = Reference(truth, 10, 8);
  const StreamResult against_full =
      RunStream(DriftDetectorOptions(), 10, 200, held_window, &full_reference);
  EXPECT_EQ(against_full.suspicions, 0);

  CalibrationFusion held_reference;
  for (int i = 0; i < 10; ++i) {
    held_reference.Add(EstimateOf(
        WithHeld(MakeReport(sampler.Draw(truth), WindowCovariance()), held, 30 * kDeg, 0.1, 0.0),
        i));
  }
  EXPECT_EQ(held_reference.estimate().IdentifiedSize(), 5);
  const StreamResult against_held =
      RunStream(DriftDetectorOptions(), 10, 200, held_window, &held_reference);
  EXPECT_EQ(against_held.suspicions, 0);

  // The same offset in an identified direction is drift.
  const CalibrationEstimate window = EstimateOf(held_window(0), 300);
  CalibrationEstimate moved = window;
  Tangent offset = Tangent::Zero();
  offset[0] = 10 * kDeg;
  PlusInPlace(offset, &moved);
  const DriftTest test = DriftDetector().Compare(moved, full_reference.estimate());
  EXPECT_EQ(test.degrees_of_freedom, 5);
  EXPECT_TRUE(test.differs) << test.Describe();
}

// The floors: a significant difference smaller than all of them does not count, one above any of
// them does.
TEST(DriftDetectorTest, MagnitudeFloorsGateSignificantDifferences) {
  const Mounting truth = NominalMounting();
  CalibrationFusion reference = Reference(truth, 400, 9);  // very precise
  // A window four times as precise (0.05 deg) sees 0.4 deg at 8 sigma.
  Tangent small = Tangent::Zero();
  small[1] = 0.4 * kDeg;
  const DriftTest below = DriftDetector().Compare(
      EstimateOf(MakeReport(Moved(truth, small), WindowCovariance() / 4.0), 500),
      reference.estimate());
  EXPECT_TRUE(below.significant) << below.Describe();
  EXPECT_FALSE(below.exceeds_floor);
  EXPECT_FALSE(below.differs);
  Tangent late = Tangent::Zero();
  late[6] = 0.006;
  const DriftTest above = DriftDetector().Compare(
      EstimateOf(MakeReport(Moved(truth, late), WindowCovariance()), 500), reference.estimate());
  EXPECT_TRUE(above.differs) << above.Describe();
  EXPECT_GT(above.time_offset_s, 0.005);
}

// The scale is never tested: a window whose scale is 30 % off is consistent.
TEST(DriftDetectorTest, ScaleNeverDrifts) {
  const Mounting truth = NominalMounting();
  const CalibrationEstimate a =
      EstimateOf(MakeReport(truth, WindowCovariance(), 1.0, 1.0, 1e-6), 0);
  const CalibrationEstimate b =
      EstimateOf(MakeReport(truth, WindowCovariance(), 1.0, 1.3, 1e-6), 1);
  EXPECT_FALSE(DriftDetector().Compare(b, a).differs);
}

TEST(DriftDetectorTest, OptionsAreValidatedAndPrintable) {
  DriftDetectorOptions options;
  std::string error;
  EXPECT_TRUE(options.IsValid(&error)) << error;
  EXPECT_NE(options.Describe().find("0.9990"), std::string::npos) << options.Describe();
  options.significance = 1.0;
  EXPECT_FALSE(options.IsValid(&error));
  options = DriftDetectorOptions();
  options.confirmations = 0;
  EXPECT_FALSE(options.IsValid(&error));
  options = DriftDetectorOptions();
  options.min_translation_m = -0.01;
  EXPECT_FALSE(options.IsValid(&error));
}

}  // namespace
}  // namespace radcal::online
