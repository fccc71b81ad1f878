#include "radcal/lcm_pose/pose_validator.hpp"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <optional>
#include <utility>

namespace radcal::lcm_pose {

const char* ToString(RejectReason reason) {
  switch (reason) {
    case RejectReason::kWrongType:
      return "wrong type";
    case RejectReason::kMalformed:
      return "malformed";
    case RejectReason::kFrameMismatch:
      return "frame mismatch";
    case RejectReason::kNonFinite:
      return "non-finite";
    case RejectReason::kBadQuaternion:
      return "bad quaternion";
    case RejectReason::kBadCovariance:
      return "bad covariance";
    case RejectReason::kNotMetric:
      return "not metric";
    case RejectReason::kStampNotIncreasing:
      return "stamp not increasing";
  }
  return "unknown";
}

bool PoseValidatorOptions::IsValid(std::string* error) const {
  std::string reasons;
  const auto fail = [&reasons](const std::string& why) {
    if (!reasons.empty()) reasons += "; ";
    reasons += why;
  };
  if (!(quaternion_norm_tolerance > 0.0 && quaternion_norm_tolerance < 0.5)) {
    fail("quaternion_norm_tolerance must be in (0, 0.5)");
  }
  if (!(covariance_tolerance >= 0.0 && covariance_tolerance < 1.0)) {
    fail("covariance_tolerance must be in [0, 1)");
  }
  if (error != nullptr) *error = reasons;
  return reasons.empty();
}

PoseValidator::PoseValidator(PoseValidatorOptions options) : options_(std::move(options)) {
  assert(options_.IsValid(nullptr));
}

std::variant<StampedPose, PoseRejection> PoseValidator::Check(const PoseMessage& message) {
  const auto reject = [](RejectReason reason, std::string detail) {
    return PoseRejection{reason, std::move(detail)};
  };

  if (!options_.expected_world_frame.empty() &&
      message.world_frame != options_.expected_world_frame) {
    return reject(RejectReason::kFrameMismatch,
                  fmt::format("world frame '{}', expected '{}'", message.world_frame,
                              options_.expected_world_frame));
  }
  if (!options_.expected_body_frame.empty() && message.body_frame != options_.expected_body_frame) {
    return reject(RejectReason::kFrameMismatch,
                  fmt::format("body frame '{}', expected '{}'", message.body_frame,
                              options_.expected_body_frame));
  }

  if (!message.p_world_body.allFinite() || !message.q_world_body_wxyz.allFinite()) {
    return reject(
        RejectReason::kNonFinite,
        fmt::format("position [{}, {}, {}], quaternion wxyz [{}, {}, {}, {}]",
                    message.p_world_body.x(), message.p_world_body.y(), message.p_world_body.z(),
                    message.q_world_body_wxyz[0], message.q_world_body_wxyz[1],
                    message.q_world_body_wxyz[2], message.q_world_body_wxyz[3]));
  }
  if (message.covariance && !message.covariance->allFinite()) {
    return reject(RejectReason::kNonFinite, "covariance has NaN or infinite entries");
  }

  const double norm = message.q_world_body_wxyz.norm();
  if (!(std::abs(norm - 1.0) <= options_.quaternion_norm_tolerance)) {
    return reject(RejectReason::kBadQuaternion,
                  fmt::format("quaternion norm {:.6g}, accepted 1 +- {:.3g}", norm,
                              options_.quaternion_norm_tolerance));
  }

  std::optional<Eigen::Matrix<double, 6, 6>> covariance;
  if (message.covariance) {
    const Eigen::Matrix<double, 6, 6>& raw = *message.covariance;
    const double scale = raw.cwiseAbs().maxCoeff();
    const double asymmetry = (raw - raw.transpose()).cwiseAbs().maxCoeff();
    if (asymmetry > options_.covariance_tolerance * scale) {
      return reject(RejectReason::kBadCovariance,
                    fmt::format("covariance asymmetric: max |C - C^T| = {:.3g} at max |C| = {:.3g}",
                                asymmetry, scale));
    }
    covariance = 0.5 * (raw + raw.transpose());
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eigen(*covariance,
                                                                           Eigen::EigenvaluesOnly);
    const double smallest = eigen.eigenvalues()(0);
    const double largest = eigen.eigenvalues()(5);
    if (smallest < -options_.covariance_tolerance * std::max(largest, 0.0)) {
      return reject(
          RejectReason::kBadCovariance,
          fmt::format("covariance not positive semi-definite: eigenvalues {:.3g} .. {:.3g}",
                      smallest, largest));
    }
  }

  if (!message.metric && !options_.accept_non_metric) {
    return reject(RejectReason::kNotMetric,
                  "pose of unknown scale (metric = false); only metric poses are accepted");
  }

  const Timestamp stamp(message.stamp_ns);
  const auto last = last_stamp_by_segment_.find(message.segment);
  if (last != last_stamp_by_segment_.end() && stamp <= last->second) {
    return reject(RejectReason::kStampNotIncreasing,
                  fmt::format("segment {}: stamp {} ns not after the previous {} ns",
                              message.segment, stamp.ns(), last->second.ns()));
  }
  last_stamp_by_segment_[message.segment] = stamp;

  StampedPose pose;
  pose.stamp = stamp;
  const Eigen::Vector4d& q = message.q_world_body_wxyz;
  pose.q_world_body = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized();
  pose.p_world_body = message.p_world_body;
  pose.covariance = covariance;
  pose.segment = message.segment;
  return pose;
}

}  // namespace radcal::lcm_pose
