// PoseValidator: the gate between poses that another program sends and the calibration.
//
// An external egomotion source is not under radcal's control: a SLAM system that lost tracking
// may send NaN, a bridge may fill the quaternion with zeros, a replayed log may jump back in time,
// a covariance may come out of float arithmetic slightly asymmetric or plainly indefinite. The
// calibration assumes none of that happens, so every message passes these checks, in this order,
// and the first one that fails names the rejection:
//   frames        world_frame / body_frame equal the expected names, where the options give them
//                 (one channel may carry several bodies; empty options accept any name);
//   finite        position, quaternion and (if present) covariance hold no NaN or infinity;
//   quaternion    | |q| - 1 | <= quaternion_norm_tolerance (a zero quaternion fails), then it is
//                 normalised, so rounding in the sender's arithmetic or text output is forgiven
//                 while a wrong convention (a norm far from 1) is not;
//   covariance    symmetric within covariance_tolerance relative to its largest entry, then
//                 symmetrised, and positive semi-definite: its smallest eigenvalue >=
//                 -covariance_tolerance x its largest (eigenvalues of an exactly PSD matrix come
//                 out of the decomposition with errors of a few eps x its norm, far below that);
//   metric        a non-metric pose (monocular SLAM, unknown scale) is refused unless
//                 accept_non_metric, because external poses are used with the scale fixed to 1;
//   stamp         strictly after the last accepted stamp of the same segment (the spline needs
//                 time to advance; an equal stamp is a duplicate). Segments are independent: a
//                 re-initialised SLAM starts a new one with its own clock history.
// Only an accepted pose advances the stamp history, so a bad message cannot block good ones.
// Decoding failures (another type, truncated bytes) are rejections too, counted by the subscriber
// under kWrongType and kMalformed.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <unordered_map>
#include <variant>

#include "radcal/core/stamped_pose.hpp"
#include "radcal/lcm_pose/pose_message.hpp"

namespace radcal::lcm_pose {

enum class RejectReason {
  kWrongType,           // an LCM message of another type on the channel
  kMalformed,           // truncated or malformed radcal.pose_t bytes
  kFrameMismatch,       // world_frame or body_frame is not the expected one
  kNonFinite,           // NaN or infinity in the position, quaternion or covariance
  kBadQuaternion,       // norm not within tolerance of 1 (zero included)
  kBadCovariance,       // asymmetric or not positive semi-definite
  kNotMetric,           // metric == false and non-metric poses are not accepted
  kStampNotIncreasing,  // not after the previous accepted stamp of its segment
};

inline constexpr std::size_t kRejectReasonCount = 8;

/// "wrong type", "malformed", "frame mismatch", ...
const char* ToString(RejectReason reason);

struct PoseRejection {
  RejectReason reason;
  std::string detail;  // what was wrong, with the values, for the log
};

struct PoseValidatorOptions {
  /// Required frame names; empty accepts any.
  std::string expected_world_frame;
  std::string expected_body_frame;
  /// Largest accepted | |q| - 1 |; in (0, 0.5).
  double quaternion_norm_tolerance = 1e-3;
  /// Relative asymmetry and negative-eigenvalue tolerance of the covariance; in [0, 1).
  double covariance_tolerance = 1e-9;
  /// Accept poses with metric == false (their scale is unknown; the consumer must estimate it
  /// per segment).
  bool accept_non_metric = false;

  /// False, with every violated condition in *error (if not null).
  bool IsValid(std::string* error) const;
};

class PoseValidator {
 public:
  /// Options must be valid (asserted).
  explicit PoseValidator(PoseValidatorOptions options);

  /// The pose (quaternion normalised, covariance symmetrised), or why the message is refused.
  std::variant<StampedPose, PoseRejection> Check(const PoseMessage& message);

  const PoseValidatorOptions& options() const { return options_; }

 private:
  PoseValidatorOptions options_;
  std::unordered_map<std::uint32_t, Timestamp> last_stamp_by_segment_;
};

}  // namespace radcal::lcm_pose
