#include "radcal/rosbag/pose_message.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>

#include "ros_message_reader.hpp"

namespace radcal::rosbag {
namespace {

using internal::RosMessageReader;

// Same acceptance rule as the TUM reader (tum_poses.cpp): a pose source that writes floats or
// rounds its quaternion stays well inside 1e-3, a wrong field layout does not.
constexpr double kQuaternionNormTolerance = 1e-3;
constexpr double kAlreadyUnitTolerance = 1e-15;
constexpr int kCovarianceEntries = 36;

// geometry_msgs/Pose into `pose`; the caller checks reader.ok() afterwards.
void ReadPose(RosMessageReader& reader, StampedPose& pose) {
  const auto px = reader.Read<double>("pose.position.x");
  const auto py = reader.Read<double>("pose.position.y");
  const auto pz = reader.Read<double>("pose.position.z");
  const auto qx = reader.Read<double>("pose.orientation.x");
  const auto qy = reader.Read<double>("pose.orientation.y");
  const auto qz = reader.Read<double>("pose.orientation.z");
  const auto qw = reader.Read<double>("pose.orientation.w");
  pose.p_world_body = Eigen::Vector3d(px, py, pz);
  pose.q_world_body = Eigen::Quaterniond(qw, qx, qy, qz);
}

void SkipDoubles(RosMessageReader& reader, std::string_view field, int count) {
  for (int i = 0; i < count; ++i) reader.Read<double>(field);
}

Result<StampedPose> Finish(RosMessageReader& reader, const internal::RosHeader& header,
                           Timestamp receive_time, StampedPose pose, std::string_view type) {
  reader.ExpectEnd();
  if (!reader.ok()) return reader.error();
  const auto fail = [&](std::string message) {
    return Error{ErrorCode::kParseError, std::string(type) + ": " + message};
  };
  if (!pose.p_world_body.allFinite() || !pose.q_world_body.coeffs().allFinite()) {
    return fail("position or orientation is not finite");
  }
  const double squared_norm = pose.q_world_body.squaredNorm();
  const double norm = std::sqrt(squared_norm);
  if (!(std::abs(norm - 1.0) <= kQuaternionNormTolerance)) {
    char text[32];
    std::snprintf(text, sizeof(text), "%.6g", norm);
    return fail(std::string("expected a unit quaternion (norm within 1e-3 of 1), found norm ") +
                text);
  }
  if (std::abs(squared_norm - 1.0) > kAlreadyUnitTolerance) pose.q_world_body.normalize();
  pose.stamp = header.stamp_is_zero ? receive_time : header.stamp;
  return pose;
}

template <typename Decode>
Result<StampedPose> DecodeChecked(const BagMessage& message, std::string_view type,
                                  std::string_view md5sum, Decode decode) {
  if (Status status = internal::CheckMessageType(message, type, md5sum); !status.ok()) {
    return status.error();
  }
  Result<StampedPose> pose = decode(message.data, message.receive_time);
  if (!pose.ok()) return internal::InMessage(message, pose.error());
  return pose;
}

}  // namespace

Result<StampedPose> DecodePoseStamped(std::span<const std::uint8_t> data, Timestamp receive_time) {
  RosMessageReader reader(data, kPoseStampedType);
  const internal::RosHeader header = reader.Header();
  StampedPose pose;
  ReadPose(reader, pose);
  return Finish(reader, header, receive_time, pose, kPoseStampedType);
}

Result<StampedPose> DecodeOdometry(std::span<const std::uint8_t> data, Timestamp receive_time) {
  RosMessageReader reader(data, kOdometryType);
  const internal::RosHeader header = reader.Header();
  reader.String("child_frame_id");
  StampedPose pose;
  ReadPose(reader, pose);
  SkipDoubles(reader, "pose.covariance", kCovarianceEntries);
  SkipDoubles(reader, "twist.twist", 6);
  SkipDoubles(reader, "twist.covariance", kCovarianceEntries);
  return Finish(reader, header, receive_time, pose, kOdometryType);
}

Result<StampedPose> DecodePoseStamped(const BagMessage& message) {
  return DecodeChecked(message, kPoseStampedType, kPoseStampedMd5sum,
                       [](std::span<const std::uint8_t> data, Timestamp receive_time) {
                         return DecodePoseStamped(data, receive_time);
                       });
}

Result<StampedPose> DecodeOdometry(const BagMessage& message) {
  return DecodeChecked(message, kOdometryType, kOdometryMd5sum,
                       [](std::span<const std::uint8_t> data, Timestamp receive_time) {
                         return DecodeOdometry(data, receive_time);
                       });
}

Result<std::vector<StampedPose>> ReadPoses(const Bag& bag, std::string_view topic) {
  const Connection* connection = nullptr;
  std::string present;
  for (const Connection& candidate : bag.connections()) {
    if (candidate.topic == topic && connection == nullptr) connection = &candidate;
    present += (present.empty() ? "" : ", ") + candidate.topic;
  }
  if (connection == nullptr) {
    return Error{ErrorCode::kNotFound, bag.source_name() + ": no topic " + std::string(topic) +
                                           " in the bag, its connections are [" + present + "]"};
  }
  const bool odometry = connection->type == kOdometryType;
  if (!odometry && connection->type != kPoseStampedType) {
    return Error{ErrorCode::kInvalidArgument, bag.source_name() + ": topic " + std::string(topic) +
                                                  " carries " + connection->type + ", expected " +
                                                  std::string(kPoseStampedType) + " or " +
                                                  std::string(kOdometryType)};
  }
  std::vector<StampedPose> poses;
  BagMessageReader messages = bag.Read(MessageOrder::kTime, {std::string(topic)});
  while (true) {
    Result<std::optional<BagMessage>> message = messages.Next();
    if (!message.ok()) return message.error();
    if (!*message) return poses;
    Result<StampedPose> pose = odometry ? DecodeOdometry(**message) : DecodePoseStamped(**message);
    if (!pose.ok()) {
      return Error{pose.error().code, bag.source_name() + ": " + pose.error().message};
    }
    poses.push_back(std::move(*pose));
  }
}

}  // namespace radcal::rosbag
