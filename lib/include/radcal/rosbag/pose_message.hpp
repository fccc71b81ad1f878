// geometry_msgs/PoseStamped and nav_msgs/Odometry -> StampedPose (camera egomotion input).
//
// Both carry a pose of a body frame in a world frame: PoseStamped as header + pose, Odometry as
// header + child_frame_id + pose with covariance + twist with covariance. The pose
// (position, orientation as x, y, z, w) is T_world_body: p_world = q * p_body + p, with the
// world frame header.frame_id and, for Odometry, the body frame child_frame_id. Only the pose is
// kept: Odometry's covariances and twist are read past (their sizes are checked) and ignored.
//
// Values must be finite and the quaternion unit within 1e-3, as for TUM files (tum_poses.hpp):
// it is then normalised, except when it already is unit to rounding level. stamp =
// header.stamp, or the bag's receive time when the header stamp is zero (as for radar scans).
#pragma once

#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "radcal/core/result.hpp"
#include "radcal/core/stamped_pose.hpp"
#include "radcal/core/time.hpp"
#include "radcal/rosbag/bag.hpp"
#include "radcal/rosbag/bag_message.hpp"

namespace radcal::rosbag {

inline constexpr std::string_view kPoseStampedType = "geometry_msgs/PoseStamped";
inline constexpr std::string_view kPoseStampedMd5sum = "d3812c3cbc69362b77dc0b19b345f8f5";
inline constexpr std::string_view kOdometryType = "nav_msgs/Odometry";
inline constexpr std::string_view kOdometryMd5sum = "cd5e73d190d741a2f92e81eda573aca7";

/// Decode serialized messages. kParseError names the field and byte offset.
Result<StampedPose> DecodePoseStamped(std::span<const std::uint8_t> data, Timestamp receive_time);
Result<StampedPose> DecodeOdometry(std::span<const std::uint8_t> data, Timestamp receive_time);

/// Check the connection's type and md5sum first (kInvalidArgument for another type,
/// kUnsupported for another definition); errors name the message's position.
Result<StampedPose> DecodePoseStamped(const BagMessage& message);
Result<StampedPose> DecodeOdometry(const BagMessage& message);

/// Every message on `topic` (PoseStamped or Odometry, chosen by the topic's type) in
/// receive-time order. kNotFound for a missing topic, kInvalidArgument for a topic of another
/// type, the first decoding error otherwise.
Result<std::vector<StampedPose>> ReadPoses(const Bag& bag, std::string_view topic);

}  // namespace radcal::rosbag
