// CalibrationEstimate from a report: parameters, covariance, scale, the identified subspace.
#include "radcal/online/calibration_estimate.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "calibration_report_builder.hpp"

namespace radcal::online {
namespace {

using calib::HeldDirection;
using testing::kDeg;
using testing::MakeReport;
using testing::NominalMounting;
using testing::WindowCovariance;
using testing::WithHeld;

TEST(CalibrationEstimateTest, FromReportCarriesTheMountingAndItsCovariance) {
  const testing::Mounting m = NominalMounting();
  const calib::CalibrationReport report = MakeReport(m, WindowCovariance(), 1.0, 0.8, 1e-4);
  const Result<CalibrationEstimate> estimate =
      EstimateFromReport(report, Timestamp(1'000), Timestamp(61'000));
  ASSERT_TRUE(estimate.ok()) << estimate.error().message;
  EXPECT_LE((estimate->T_cr.R - m.R_cr).norm(), 1e-15);
  EXPECT_LE((estimate->T_cr.t - m.t_cr).norm(), 1e-15);
  EXPECT_DOUBLE_EQ(estimate->time_offset_s, m.tau_s);
  EXPECT_LE((estimate->covariance - WindowCovariance()).norm(), 1e-20);
  EXPECT_TRUE(estimate->scale_estimated);
  EXPECT_DOUBLE_EQ(estimate->scale, 0.8);
  EXPECT_DOUBLE_EQ(estimate->scale_variance, 1e-4);
  EXPECT_EQ(estimate->window_begin, Timestamp(1'000));
  EXPECT_EQ(estimate->window_end, Timestamp(61'000));
  EXPECT_EQ(estimate->IdentifiedSize(), 7);
  // Fully identified: the information is the inverse covariance.
  EXPECT_LE((estimate->Information() * WindowCovariance() - TangentMatrix::Identity()).norm(),
            1e-9);
  EXPECT_NE(estimate->Describe().find("scale = 0.8000"), std::string::npos) << estimate->Describe();
}

TEST(CalibrationEstimateTest, MetricEgomotionHasNoScaleEstimate) {
  const Result<CalibrationEstimate> estimate = EstimateFromReport(
      MakeReport(NominalMounting(), WindowCovariance()), Timestamp(0), Timestamp(1));
  ASSERT_TRUE(estimate.ok());
  EXPECT_FALSE(estimate->scale_estimated);
  EXPECT_DOUBLE_EQ(estimate->scale, 1.0);
  EXPECT_DOUBLE_EQ(estimate->scale_variance, 0.0);
}

// Several scale segments: the latest (last in time) is the egomotion source's current scale.
TEST(CalibrationEstimateTest, SeveralSegmentsCarryTheLatestScale) {
  calib::CalibrationReport report = MakeReport(NominalMounting(), WindowCovariance());
  calib::CalibrationResult& r = report.result;
  r.parameters.scale = 0.5;
  r.parameters.segment_scales = {{3, 0.5}, {4, 0.7}};
  r.parameter_names = {"rot_x", "rot_y", "rot_z", "t_x", "t_y", "t_z", "tau", "scale_3", "scale_4"};
  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(9, 9);
  P.topLeftCorner<7, 7>() = WindowCovariance();
  P(7, 7) = 4e-4;
  P(8, 8) = 9e-4;
  r.covariance = P;
  const Result<CalibrationEstimate> estimate =
      EstimateFromReport(report, Timestamp(0), Timestamp(1));
  ASSERT_TRUE(estimate.ok());
  EXPECT_TRUE(estimate->scale_estimated);
  EXPECT_DOUBLE_EQ(estimate->scale, 0.7);
  EXPECT_DOUBLE_EQ(estimate->scale_variance, 9e-4);
}

TEST(CalibrationEstimateTest, FromReportRefusesWhatIsNoEstimate) {
  calib::CalibrationReport degenerate = MakeReport(NominalMounting(), WindowCovariance());
  degenerate.result.status = calib::CalibrationStatus::kDegenerate;
  degenerate.result.message = "translation along camera y is weakly excited";
  const Result<CalibrationEstimate> a = EstimateFromReport(degenerate, Timestamp(0), Timestamp(1));
  ASSERT_FALSE(a.ok());
  EXPECT_EQ(a.error().code, ErrorCode::kFailedPrecondition);
  EXPECT_NE(a.error().message.find("weakly excited"), std::string::npos);

  calib::CalibrationReport no_covariance = MakeReport(NominalMounting(), WindowCovariance());
  no_covariance.result.has_covariance = false;
  EXPECT_FALSE(EstimateFromReport(no_covariance, Timestamp(0), Timestamp(1)).ok());
  no_covariance.result.has_covariance = true;
  no_covariance.result.covariance(2, 2) = std::nan("");
  EXPECT_FALSE(EstimateFromReport(no_covariance, Timestamp(0), Timestamp(1)).ok());

  const Result<CalibrationEstimate> reversed = EstimateFromReport(
      MakeReport(NominalMounting(), WindowCovariance()), Timestamp(2), Timestamp(1));
  ASSERT_FALSE(reversed.ok());
  EXPECT_EQ(reversed.error().code, ErrorCode::kInvalidArgument);
}

// A held rotation axis and translation direction leave a 5-dim identified subspace orthogonal to
// them; the information there is that of the data, along them zero.
TEST(CalibrationEstimateTest, HeldDirectionsAreOutsideTheIdentifiedSubspace) {
  const Eigen::Vector3d about = Eigen::Vector3d(0.1, 0.0, 1.0).normalized();
  const Eigen::Vector3d along = Eigen::Vector3d(0.0, 1.0, 0.05).normalized();
  const std::vector<HeldDirection> held = {{HeldDirection::Kind::kRotation, about},
                                           {HeldDirection::Kind::kTranslation, along}};
  const calib::CalibrationReport report =
      WithHeld(MakeReport(NominalMounting(), WindowCovariance()), held, 30 * kDeg, 0.1, 0.0);
  const Result<CalibrationEstimate> estimate =
      EstimateFromReport(report, Timestamp(0), Timestamp(1));
  ASSERT_TRUE(estimate.ok());
  ASSERT_EQ(estimate->IdentifiedSize(), 5);
  const TangentBasis& B = estimate->identified_basis;
  EXPECT_LE((B.transpose() * B - Eigen::MatrixXd::Identity(5, 5)).norm(), 1e-12);
  Tangent a_rot = Tangent::Zero();
  a_rot.head<3>() = about;
  Tangent a_t = Tangent::Zero();
  a_t.segment<3>(3) = along;
  EXPECT_LE((B.transpose() * a_rot).norm(), 1e-12);
  EXPECT_LE((B.transpose() * a_t).norm(), 1e-12);
  const TangentMatrix J = estimate->Information();
  EXPECT_LE((J * a_rot).norm(), 1e-9 * J.norm());
  EXPECT_LE((J * a_t).norm(), 1e-9 * J.norm());
  // The prior's 30 deg are not the window's: the identified stddevs stay the data's.
  EXPECT_GT(estimate->Stddev().head<3>().maxCoeff(), 10 * kDeg);
  EXPECT_LT(estimate->IdentifiedStddev().head<3>().maxCoeff(), 0.2 * kDeg);
  EXPECT_LT(estimate->IdentifiedStddev().segment<3>(3).maxCoeff(), 0.01);
  EXPECT_NE(estimate->Describe().find("held: rotation about camera"), std::string::npos);
}

TEST(CalibrationEstimateTest, MinusAndPlusAreInverse) {
  CalibrationEstimate a;
  a.T_cr.R = NominalMounting().R_cr;
  a.T_cr.t = Eigen::Vector3d(0.1, 0.2, 0.3);
  a.time_offset_s = 0.01;
  Tangent delta;
  delta << 0.02, -0.01, 0.03, 0.01, -0.02, 0.005, -0.003;
  CalibrationEstimate b = a;
  PlusInPlace(delta, &b);
  EXPECT_LE((Minus(b, a) - delta).norm(), 1e-14);
  // The left perturbation: R_b = Exp(rot) R_a.
  EXPECT_LE(
      (b.T_cr.R - geometry::ExpSO3<double>(Eigen::Vector3d(delta.head<3>())) * a.T_cr.R).norm(),
      1e-15);
}

TEST(CalibrationEstimateTest, CommonAndUnionSubspaces) {
  const TangentBasis full = TangentMatrix::Identity();
  const TangentBasis no_z_rotation =
      IdentifiedBasis({{HeldDirection::Kind::kRotation, Eigen::Vector3d::UnitZ()}});
  const TangentBasis no_x_translation =
      IdentifiedBasis({{HeldDirection::Kind::kTranslation, Eigen::Vector3d::UnitX()}});
  EXPECT_EQ(CommonSubspace(full, no_z_rotation).cols(), 6);
  EXPECT_EQ(CommonSubspace(no_z_rotation, no_x_translation).cols(), 5);
  EXPECT_EQ(UnionSubspace(no_z_rotation, no_x_translation).cols(), 7);
  EXPECT_EQ(UnionSubspace(no_z_rotation, no_z_rotation).cols(), 6);
  // Held axes 2 deg apart count as the same axis: the planes orthogonal to them are shared.
  const Eigen::Vector3d tilted = Eigen::Vector3d(std::sin(2 * kDeg), 0.0, std::cos(2 * kDeg));
  const TangentBasis no_tilted_rotation =
      IdentifiedBasis({{HeldDirection::Kind::kRotation, tilted}});
  EXPECT_EQ(CommonSubspace(no_z_rotation, no_tilted_rotation).cols(), 6);
  EXPECT_EQ(UnionSubspace(no_z_rotation, no_tilted_rotation).cols(), 6);
  // 20 deg apart they are two axes.
  const Eigen::Vector3d far = Eigen::Vector3d(std::sin(20 * kDeg), 0.0, std::cos(20 * kDeg));
  const TangentBasis no_far_rotation = IdentifiedBasis({{HeldDirection::Kind::kRotation, far}});
  EXPECT_EQ(CommonSubspace(no_z_rotation, no_far_rotation).cols(), 5);
  EXPECT_EQ(UnionSubspace(no_z_rotation, no_far_rotation).cols(), 7);
  EXPECT_EQ(CommonSubspace(TangentBasis(kTangentSize, 0), full).cols(), 0);
}

}  // namespace
}  // namespace radcal::online
