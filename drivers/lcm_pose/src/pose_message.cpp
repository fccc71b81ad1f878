#include "radcal/lcm_pose/pose_message.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cassert>
#include <cstring>
#include <radcal/pose_t.hpp>
#include <utility>

namespace radcal::lcm_pose {
namespace {

using RowMajor6 = Eigen::Matrix<double, 6, 6, Eigen::RowMajor>;

// Bytes after the two frame names: position[3], orientation_wxyz[4] (doubles), has_covariance
// (int8), covariance[36] (doubles), segment (int32), metric (int8).
constexpr std::size_t kTailBytes = 3 * 8 + 4 * 8 + 1 + 36 * 8 + 4 + 1;
constexpr std::size_t kFingerprintBytes = 8;
// LCM_MAX_MESSAGE_SIZE: no transport delivers more, and it keeps sizes within the int API of the
// generated code.
constexpr std::size_t kMaxMessageBytes = std::size_t{1} << 28;

std::uint64_t ReadBigEndian(const std::uint8_t* bytes, std::size_t count) {
  std::uint64_t value = 0;
  for (std::size_t i = 0; i < count; ++i) value = (value << 8) | bytes[i];
  return value;
}

/// Checks the LCM string at *pos (int32 length including the NUL, then the bytes) and moves past
/// it. The generated decoder checks only that the length fits, not that it is >= 1, nor the NULs.
std::optional<Error> SkipString(const std::uint8_t* bytes, std::size_t size, std::size_t* pos,
                                const char* field) {
  if (size - *pos < 4) {
    return Error{ErrorCode::kParseError,
                 fmt::format("radcal.pose_t truncated at byte {} ({} length)", *pos, field)};
  }
  const auto length =
      static_cast<std::int32_t>(static_cast<std::uint32_t>(ReadBigEndian(bytes + *pos, 4)));
  const std::size_t left = size - *pos - 4;
  if (length < 1 || static_cast<std::size_t>(length) > left) {
    return Error{ErrorCode::kParseError,
                 fmt::format("radcal.pose_t byte {}: {} length {} out of range (1..{} bytes left)",
                             *pos, field, length, left)};
  }
  const std::size_t end = *pos + 4 + static_cast<std::size_t>(length);
  if (bytes[end - 1] != 0) {
    return Error{ErrorCode::kParseError,
                 fmt::format("radcal.pose_t byte {}: {} is not NUL-terminated", *pos, field)};
  }
  // LCM strings are C strings: the generated encoder would cut a name at an inner NUL.
  if (std::memchr(bytes + *pos + 4, 0, static_cast<std::size_t>(length) - 1) != nullptr) {
    return Error{ErrorCode::kParseError,
                 fmt::format("radcal.pose_t byte {}: {} contains a NUL", *pos, field)};
  }
  *pos = end;
  return std::nullopt;
}

}  // namespace

PoseMessage MakePoseMessage(const StampedPose& pose, std::string world_frame,
                            std::string body_frame, bool metric) {
  PoseMessage message;
  message.stamp_ns = pose.stamp.ns();
  message.world_frame = std::move(world_frame);
  message.body_frame = std::move(body_frame);
  message.p_world_body = pose.p_world_body;
  const Eigen::Quaterniond& q = pose.q_world_body;
  message.q_world_body_wxyz = Eigen::Vector4d(q.w(), q.x(), q.y(), q.z());
  message.covariance = pose.covariance;
  message.segment = pose.segment;
  message.metric = metric;
  return message;
}

std::vector<std::uint8_t> EncodePoseMessage(const PoseMessage& message) {
  radcal::pose_t wire;
  wire.stamp_ns = message.stamp_ns;
  wire.world_frame = message.world_frame;
  wire.body_frame = message.body_frame;
  std::copy_n(message.p_world_body.data(), 3, wire.position);
  std::copy_n(message.q_world_body_wxyz.data(), 4, wire.orientation_wxyz);
  wire.has_covariance = message.covariance.has_value() ? 1 : 0;
  const RowMajor6 covariance = message.covariance.value_or(RowMajor6::Zero());
  std::copy_n(covariance.data(), 36, wire.covariance);
  wire.segment = static_cast<std::int32_t>(message.segment);
  wire.metric = message.metric ? 1 : 0;

  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(wire.getEncodedSize()));
  const int written = wire.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  assert(written == static_cast<int>(bytes.size()));
  (void)written;
  return bytes;
}

Result<PoseMessage> DecodePoseMessage(const void* data, std::size_t size) {
  const auto* bytes = static_cast<const std::uint8_t*>(data);
  if (size < kFingerprintBytes) {
    return Error{ErrorCode::kParseError,
                 fmt::format("{} bytes: shorter than an LCM type fingerprint", size)};
  }
  const auto expected = static_cast<std::uint64_t>(radcal::pose_t::getHash());
  const std::uint64_t fingerprint = ReadBigEndian(bytes, kFingerprintBytes);
  if (fingerprint != expected) {
    return Error{ErrorCode::kUnsupported,
                 fmt::format("LCM type fingerprint {:#018x} is not radcal.pose_t ({:#018x})",
                             fingerprint, expected)};
  }
  if (size > kMaxMessageBytes) {
    return Error{ErrorCode::kParseError,
                 fmt::format("{} bytes: larger than LCM's message limit", size)};
  }
  std::size_t pos = kFingerprintBytes;
  if (size - pos < 8) {
    return Error{ErrorCode::kParseError,
                 fmt::format("radcal.pose_t truncated at byte {} (stamp_ns)", pos)};
  }
  pos += 8;
  if (auto error = SkipString(bytes, size, &pos, "world_frame")) return *error;
  if (auto error = SkipString(bytes, size, &pos, "body_frame")) return *error;
  if (size - pos != kTailBytes) {
    return Error{ErrorCode::kParseError,
                 fmt::format("radcal.pose_t is {} bytes: {} bytes follow the frame names at byte "
                             "{}, the fixed fields take {}",
                             size, size - pos, pos, kTailBytes)};
  }
  radcal::pose_t wire;
  const int consumed = wire.decode(data, 0, static_cast<int>(size));
  if (consumed != static_cast<int>(size)) {
    return Error{ErrorCode::kParseError,
                 fmt::format("radcal.pose_t of {} bytes did not decode ({})", size, consumed)};
  }

  PoseMessage message;
  message.stamp_ns = wire.stamp_ns;
  message.world_frame = wire.world_frame;
  message.body_frame = wire.body_frame;
  message.p_world_body = Eigen::Map<const Eigen::Vector3d>(wire.position);
  message.q_world_body_wxyz = Eigen::Map<const Eigen::Vector4d>(wire.orientation_wxyz);
  if (wire.has_covariance != 0) {
    message.covariance = Eigen::Matrix<double, 6, 6>(Eigen::Map<const RowMajor6>(wire.covariance));
  }
  message.segment = static_cast<std::uint32_t>(wire.segment);
  message.metric = wire.metric != 0;
  return message;
}

}  // namespace radcal::lcm_pose
