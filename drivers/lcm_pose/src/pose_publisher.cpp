#include "radcal/lcm_pose/pose_publisher.hpp"

#include <cstdint>
#include <vector>

namespace radcal::lcm_pose {

Status PublishPose(LcmBus& bus, const std::string& channel, const PoseMessage& message) {
  const std::vector<std::uint8_t> bytes = EncodePoseMessage(message);
  return bus.Publish(channel, bytes.data(), bytes.size());
}

}  // namespace radcal::lcm_pose
