// AcceptanceGate: one test per reason, in the order the gate checks them.
#include "radcal/online/acceptance_gate.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>

#include "calibration_report_builder.hpp"

namespace radcal::online {
namespace {

using calib::HeldDirection;
using testing::DiagonalCovariance;
using testing::kDeg;
using testing::MakeReport;
using testing::NominalMounting;
using testing::WindowCovariance;
using testing::WithHeld;

calib::CalibrationReport GoodReport() {
  return MakeReport(NominalMounting(), WindowCovariance());
}

void ExpectRejected(const calib::CalibrationReport& report, RejectionReason reason,
                    const std::string& words) {
  const Verdict verdict = AcceptanceGate().Evaluate(report);
  EXPECT_FALSE(verdict.accepted);
  EXPECT_EQ(verdict.reason, reason) << ToString(verdict.reason) << ": " << verdict.message;
  EXPECT_NE(verdict.message.find(words), std::string::npos) << verdict.message;
}

TEST(AcceptanceGateTest, AcceptsAGoodWindow) {
  const Verdict verdict = AcceptanceGate().Evaluate(GoodReport());
  EXPECT_TRUE(verdict.accepted) << verdict.message;
  EXPECT_EQ(verdict.reason, RejectionReason::kNone);
  EXPECT_NE(verdict.message.find("accepted"), std::string::npos);
}

TEST(AcceptanceGateTest, StatusNotOkIsRejectedWithThePipelinesMessage) {
  calib::CalibrationReport failed = GoodReport();
  failed.result.status = calib::CalibrationStatus::kFailed;
  failed.result.message = "too few radar frames (12)";
  ExpectRejected(failed, RejectionReason::kFailed, "too few radar frames (12)");
  calib::CalibrationReport degenerate = GoodReport();
  degenerate.result.status = calib::CalibrationStatus::kDegenerate;
  degenerate.result.message = "translation along camera y is weakly excited: rotate about x or z";
  ExpectRejected(degenerate, RejectionReason::kDegenerate, "weakly excited: rotate about x or z");
}

TEST(AcceptanceGateTest, OkWithoutCovarianceIsRejected) {
  calib::CalibrationReport report = GoodReport();
  report.result.has_covariance = false;
  ExpectRejected(report, RejectionReason::kNoCovariance, "covariance");
  report.result.has_covariance = true;
  report.result.covariance = Eigen::MatrixXd::Identity(6, 6);
  ExpectRejected(report, RejectionReason::kNoCovariance, "covariance");
}

TEST(AcceptanceGateTest, StaticSceneRefusalIsRejected) {
  calib::CalibrationReport report = GoodReport();
  report.static_scene_refused = true;
  report.static_scene_message =
      "1900 of 4000 checked detections have no static world point: more than the trajectory and "
      "calibration can explain, nothing removed";
  ExpectRejected(report, RejectionReason::kStaticSceneRefused, "nothing removed");
}

TEST(AcceptanceGateTest, ImplausibleResidualIsRejected) {
  ExpectRejected(MakeReport(NominalMounting(), WindowCovariance(), 2.5),
                 RejectionReason::kResidualTooHigh, "2.500 above 2.000");
  ExpectRejected(MakeReport(NominalMounting(), WindowCovariance(), std::nan("")),
                 RejectionReason::kResidualTooHigh, "above");
  ExpectRejected(MakeReport(NominalMounting(), WindowCovariance(), 0.3),
                 RejectionReason::kResidualTooLow, "0.300 below 0.500");
  // The range's ends are plausible.
  EXPECT_TRUE(
      AcceptanceGate().Evaluate(MakeReport(NominalMounting(), WindowCovariance(), 2.0)).accepted);
  EXPECT_TRUE(
      AcceptanceGate().Evaluate(MakeReport(NominalMounting(), WindowCovariance(), 0.5)).accepted);
}

// Each group fails on its worst axis alone.
TEST(AcceptanceGateTest, UncertainGroupsAreRejected) {
  TangentMatrix P = DiagonalCovariance(0.1 * kDeg, 0.005, 0.0005);
  P(2, 2) = std::pow(0.6 * kDeg, 2);
  ExpectRejected(MakeReport(NominalMounting(), P), RejectionReason::kRotationUncertain,
                 "rotation stddev 0.600 deg above 0.500 deg");
  P = DiagonalCovariance(0.1 * kDeg, 0.005, 0.0005);
  P(4, 4) = 0.025 * 0.025;
  ExpectRejected(MakeReport(NominalMounting(), P), RejectionReason::kTranslationUncertain,
                 "translation stddev 25.0 mm above 20.0 mm");
  P = DiagonalCovariance(0.1 * kDeg, 0.005, 0.0005);
  P(6, 6) = 0.003 * 0.003;
  ExpectRejected(MakeReport(NominalMounting(), P), RejectionReason::kTimeOffsetUncertain,
                 "time offset stddev 3.00 ms above 2.00 ms");
  // Just inside every limit.
  EXPECT_TRUE(
      AcceptanceGate()
          .Evaluate(MakeReport(NominalMounting(), DiagonalCovariance(0.49 * kDeg, 0.0199, 0.00199)))
          .accepted);
}

// The prior's 30 deg and 10 cm along held directions say nothing of the window.
TEST(AcceptanceGateTest, HeldDirectionsNeitherFailNorPassTheGate) {
  const std::vector<HeldDirection> held = {
      {HeldDirection::Kind::kRotation, Eigen::Vector3d(0.0, 0.1, 1.0).normalized()},
      {HeldDirection::Kind::kTranslation, Eigen::Vector3d(0.0, -1.0, 0.0)}};
  const Verdict good = AcceptanceGate().Evaluate(WithHeld(GoodReport(), held, 30 * kDeg, 0.1, 0.0));
  EXPECT_TRUE(good.accepted) << good.message;
  // Across the held rotation axis the window is still judged.
  TangentMatrix P = WindowCovariance();
  P(0, 0) = std::pow(0.8 * kDeg, 2);
  const Verdict poor = AcceptanceGate().Evaluate(
      WithHeld(MakeReport(NominalMounting(), P), held, 30 * kDeg, 0.1, 0.0));
  EXPECT_EQ(poor.reason, RejectionReason::kRotationUncertain) << poor.message;
}

TEST(AcceptanceGateTest, OptionsAreValidatedAndPrintable) {
  AcceptanceGateOptions options;
  std::string error;
  EXPECT_TRUE(options.IsValid(&error)) << error;
  EXPECT_NE(options.Describe().find("0.500 deg"), std::string::npos) << options.Describe();
  options.max_translation_stddev_m = 0.0;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("stddev"), std::string::npos);
  options = AcceptanceGateOptions();
  options.min_radar_whitened_rms = 3.0;
  EXPECT_FALSE(options.IsValid(&error));
  // A stricter gate rejects what the default accepts.
  options = AcceptanceGateOptions();
  options.max_rotation_stddev_rad = 0.05 * kDeg;
  EXPECT_EQ(AcceptanceGate(options).Evaluate(GoodReport()).reason,
            RejectionReason::kRotationUncertain);
}

TEST(AcceptanceGateTest, ReasonNamesAreDistinctAndStable) {
  std::set<std::string> names;
  for (int i = 0; i < kRejectionReasonCount; ++i) {
    names.insert(ToString(static_cast<RejectionReason>(i)));
  }
  EXPECT_EQ(names.size(), static_cast<std::size_t>(kRejectionReasonCount));
  EXPECT_STREQ(ToString(RejectionReason::kStaticSceneRefused), "static_scene_refused");
  EXPECT_STREQ(ToString(RejectionReason::kRotationUncertain), "rotation_uncertain");
  EXPECT_EQ(static_cast<int>(RejectionReason::kFailed), 1);
}

}  // namespace
}  // namespace radcal::online
