// PoseMessage: the content of one radcal.pose_t LCM message (msgs/lcm/radcal/pose_t.lcm) in radcal
// types, and its exact wire encoding.
//
// A user who already runs a SLAM system, a stereo rig or a GNSS/INS publishes its poses as
// radcal.pose_t; radcal subscribes and uses them as the camera egomotion T_wc. The wire format is
// LCM's: an 8-byte type fingerprint (a hash of the .lcm definition) followed by the fields, big
// endian, doubles as IEEE 754, so every value survives the trip bit for bit.
//
// Decoding is the one place where bytes from the network meet radcal. The code that lcm-gen writes
// trusts the string lengths on the wire (a length of 0 or below makes it construct a string of
// size_t(-1) bytes), so DecodePoseMessage walks the layout itself before handing the bytes to it,
// and it insists that the message fills the buffer exactly: a message of another type, a truncated
// one and one with trailing bytes are all refused with a precise reason. The content is not judged
// here (NaN, a zero quaternion, a bad covariance): that is PoseValidator's job.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "radcal/core/result.hpp"
#include "radcal/core/stamped_pose.hpp"

namespace radcal::lcm_pose {

struct PoseMessage {
  /// Nanoseconds on the source's own clock.
  std::int64_t stamp_ns = 0;
  std::string world_frame;
  std::string body_frame;
  Eigen::Vector3d p_world_body = Eigen::Vector3d::Zero();
  /// [w, x, y, z], as sent: not normalised and not checked.
  Eigen::Vector4d q_world_body_wxyz = Eigen::Vector4d(1.0, 0.0, 0.0, 0.0);
  /// Order [rotation (left perturbation, world frame); position], as in StampedPose.
  std::optional<Eigen::Matrix<double, 6, 6>> covariance;
  std::uint32_t segment = 0;
  bool metric = true;
};

/// The message for a pose that radcal already holds (a bridge or a test publishing it).
PoseMessage MakePoseMessage(const StampedPose& pose, std::string world_frame,
                            std::string body_frame, bool metric);

/// The LCM encoding of radcal.pose_t, fingerprint included.
std::vector<std::uint8_t> EncodePoseMessage(const PoseMessage& message);

/// Errors: kUnsupported when the bytes carry another LCM type's fingerprint; kParseError when
/// they are a truncated or malformed radcal.pose_t (shorter than a fingerprint, a string length
/// out of range or without its terminating NUL, missing or trailing bytes). The message says which
/// and where.
Result<PoseMessage> DecodePoseMessage(const void* data, std::size_t size);

}  // namespace radcal::lcm_pose
