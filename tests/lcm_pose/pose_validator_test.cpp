#include "radcal/lcm_pose/pose_validator.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <variant>

namespace radcal::lcm_pose {
namespace {

using Matrix6 = Eigen::Matrix<double, 6, 6>;

PoseMessage Good(std::int64_t stamp_ns, std::uint32_t segment = 0) {
  PoseMessage message;
  message.stamp_ns = stamp_ns;
  message.world_frame = "map";
  message.body_frame = "camera";
  message.p_world_body = Eigen::Vector3d(0.5, -1.0, 2.0);
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.2, -0.4, 0.9).normalized()));
  message.q_world_body_wxyz = Eigen::Vector4d(q.w(), q.x(), q.y(), q.z());
  message.segment = segment;
  message.metric = true;
  return message;
}

Matrix6 SymmetricPositiveDefinite() {
  Matrix6 a;
  for (int r = 0; r < 6; ++r) {
    for (int c = 0; c < 6; ++c) a(r, c) = std::sin(1.0 + 7.0 * r + 3.0 * c);
  }
  const Matrix6 product = 1e-4 * (a * a.transpose()) + 1e-6 * Matrix6::Identity();
  return 0.5 * (product + product.transpose());  // exactly symmetric
}

std::optional<RejectReason> ReasonOf(const std::variant<StampedPose, PoseRejection>& outcome) {
  if (const auto* rejection = std::get_if<PoseRejection>(&outcome)) return rejection->reason;
  return std::nullopt;
}

TEST(PoseValidator, AcceptsAGoodPoseUnchanged) {
  PoseValidator validator({});
  PoseMessage message = Good(100, 4);
  message.covariance = SymmetricPositiveDefinite();
  const auto outcome = validator.Check(message);
  ASSERT_TRUE(std::holds_alternative<StampedPose>(outcome))
      << std::get<PoseRejection>(outcome).detail;
  const StampedPose& pose = std::get<StampedPose>(outcome);
  EXPECT_EQ(pose.stamp, Timestamp(100));
  EXPECT_EQ(pose.segment, 4u);
  EXPECT_EQ(pose.p_world_body, message.p_world_body);
  // A unit quaternion is normalised again: a few roundings, a few ulps.
  EXPECT_NEAR(pose.q_world_body.w(), message.q_world_body_wxyz[0], 1e-15);
  EXPECT_NEAR(pose.q_world_body.z(), message.q_world_body_wxyz[3], 1e-15);
  ASSERT_TRUE(pose.covariance.has_value());
  EXPECT_EQ(*pose.covariance, *message.covariance);  // symmetrising a symmetric matrix is exact
}

TEST(PoseValidator, NormalisesAQuaternionWithinTolerance) {
  PoseValidator validator({});
  PoseMessage message = Good(1);
  message.q_world_body_wxyz *= 1.0009;  // |q| - 1 = 9e-4 < 1e-3
  const auto outcome = validator.Check(message);
  ASSERT_TRUE(std::holds_alternative<StampedPose>(outcome));
  EXPECT_NEAR(std::get<StampedPose>(outcome).q_world_body.norm(), 1.0, 1e-15);
  EXPECT_NEAR(std::get<StampedPose>(outcome).q_world_body.w(), Good(1).q_world_body_wxyz[0], 1e-15);
}

TEST(PoseValidator, RejectsQuaternionsFarFromUnitNorm) {
  PoseValidator validator({});
  PoseMessage zero = Good(1);
  zero.q_world_body_wxyz.setZero();
  EXPECT_EQ(ReasonOf(validator.Check(zero)), RejectReason::kBadQuaternion);
  PoseMessage long_q = Good(2);
  long_q.q_world_body_wxyz *= 1.0011;
  EXPECT_EQ(ReasonOf(validator.Check(long_q)), RejectReason::kBadQuaternion);
  PoseMessage xyzw_as_degrees = Good(3);
  xyzw_as_degrees.q_world_body_wxyz = Eigen::Vector4d(0, 0, 90, 0);
  EXPECT_EQ(ReasonOf(validator.Check(xyzw_as_degrees)), RejectReason::kBadQuaternion);
}

TEST(PoseValidator, RejectsNonFiniteValues) {
  PoseValidator validator({});
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  PoseMessage position = Good(1);
  position.p_world_body.y() = nan;
  EXPECT_EQ(ReasonOf(validator.Check(position)), RejectReason::kNonFinite);
  PoseMessage orientation = Good(2);
  orientation.q_world_body_wxyz[2] = -inf;
  EXPECT_EQ(ReasonOf(validator.Check(orientation)), RejectReason::kNonFinite);
  PoseMessage covariance = Good(3);
  covariance.covariance = SymmetricPositiveDefinite();
  (*covariance.covariance)(4, 4) = inf;
  EXPECT_EQ(ReasonOf(validator.Check(covariance)), RejectReason::kNonFinite);
  // None of them advanced the stamp history.
  EXPECT_TRUE(std::holds_alternative<StampedPose>(validator.Check(Good(1))));
}

TEST(PoseValidator, RejectsIndefiniteCovariance) {
  PoseValidator validator({});
  PoseMessage message = Good(1);
  Matrix6 covariance = Matrix6::Identity() * 1e-4;
  // Positive diagonal, but the (rotation x, position x) block [[1, 2], [2, 1]] e-4 has an
  // eigenvalue of -1e-4.
  covariance(0, 3) = covariance(3, 0) = 2e-4;
  message.covariance = covariance;
  EXPECT_EQ(ReasonOf(validator.Check(message)), RejectReason::kBadCovariance);
  message.covariance = -SymmetricPositiveDefinite();
  EXPECT_EQ(ReasonOf(validator.Check(message)), RejectReason::kBadCovariance);
}

TEST(PoseValidator, RejectsAsymmetricCovarianceAndSymmetrisesRoundingNoise) {
  PoseValidator validator({});
  PoseMessage asymmetric = Good(1);
  asymmetric.covariance = SymmetricPositiveDefinite();
  (*asymmetric.covariance)(1, 5) += 1e-3 * asymmetric.covariance->cwiseAbs().maxCoeff();
  EXPECT_EQ(ReasonOf(validator.Check(asymmetric)), RejectReason::kBadCovariance);

  PoseMessage rounded = Good(2);
  const Matrix6 exact = SymmetricPositiveDefinite();
  rounded.covariance = exact;
  const double noise = 1e-12 * exact.cwiseAbs().maxCoeff();  // below the 1e-9 tolerance
  (*rounded.covariance)(1, 5) += noise;
  const auto outcome = validator.Check(rounded);
  ASSERT_TRUE(std::holds_alternative<StampedPose>(outcome));
  const Matrix6& accepted = *std::get<StampedPose>(outcome).covariance;
  EXPECT_EQ(accepted, accepted.transpose());
  EXPECT_NEAR(accepted(1, 5), exact(1, 5) + 0.5 * noise, 1e-3 * noise);
}

TEST(PoseValidator, AcceptsASingularPositiveSemiDefiniteCovariance) {
  PoseValidator validator({});
  PoseMessage message = Good(1);
  Matrix6 covariance = Matrix6::Zero();
  covariance.diagonal() << 1e-6, 1e-6, 1e-6, 0.0, 1e-4, 1e-4;  // position x known exactly
  message.covariance = covariance;
  EXPECT_TRUE(std::holds_alternative<StampedPose>(validator.Check(message)));
}

TEST(PoseValidator, StampsIncreaseStrictlyPerSegment) {
  PoseValidator validator({});
  EXPECT_TRUE(std::holds_alternative<StampedPose>(validator.Check(Good(1000, 0))));
  EXPECT_TRUE(std::holds_alternative<StampedPose>(validator.Check(Good(2000, 0))));
  EXPECT_EQ(ReasonOf(validator.Check(Good(2000, 0))), RejectReason::kStampNotIncreasing);
  EXPECT_EQ(ReasonOf(validator.Check(Good(1500, 0))), RejectReason::kStampNotIncreasing);
  // A new segment has its own history, even on an earlier clock.
  EXPECT_TRUE(std::holds_alternative<StampedPose>(validator.Check(Good(10, 1))));
  EXPECT_TRUE(std::holds_alternative<StampedPose>(validator.Check(Good(2001, 0))));
  EXPECT_EQ(ReasonOf(validator.Check(Good(10, 1))), RejectReason::kStampNotIncreasing);
}

TEST(PoseValidator, ChecksFramesWhenAsked) {
  PoseValidatorOptions options;
  options.expected_world_frame = "map";
  options.expected_body_frame = "camera";
  PoseValidator validator(options);
  PoseMessage imu = Good(1);
  imu.body_frame = "imu";
  EXPECT_EQ(ReasonOf(validator.Check(imu)), RejectReason::kFrameMismatch);
  PoseMessage odom = Good(2);
  odom.world_frame = "odom";
  EXPECT_EQ(ReasonOf(validator.Check(odom)), RejectReason::kFrameMismatch);
  EXPECT_TRUE(std::holds_alternative<StampedPose>(validator.Check(Good(3))));

  PoseValidator any({});
  EXPECT_TRUE(std::holds_alternative<StampedPose>(any.Check(imu)));
}

TEST(PoseValidator, NonMetricPosesOnlyWhenAccepted) {
  PoseMessage monocular = Good(1);
  monocular.metric = false;
  PoseValidator strict({});
  EXPECT_EQ(ReasonOf(strict.Check(monocular)), RejectReason::kNotMetric);
  PoseValidatorOptions options;
  options.accept_non_metric = true;
  PoseValidator lenient(options);
  EXPECT_TRUE(std::holds_alternative<StampedPose>(lenient.Check(monocular)));
}

TEST(PoseValidator, OptionsAreValidated) {
  PoseValidatorOptions options;
  options.quaternion_norm_tolerance = 0.0;
  options.covariance_tolerance = std::numeric_limits<double>::quiet_NaN();
  std::string error;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("quaternion_norm_tolerance"), std::string::npos);
  EXPECT_NE(error.find("covariance_tolerance"), std::string::npos);
  EXPECT_TRUE(PoseValidatorOptions{}.IsValid(nullptr));
}

TEST(PoseValidator, EveryReasonHasAName) {
  for (std::size_t i = 0; i < kRejectReasonCount; ++i) {
    EXPECT_STRNE(ToString(static_cast<RejectReason>(i)), "unknown") << i;
  }
}

}  // namespace
}  // namespace radcal::lcm_pose
