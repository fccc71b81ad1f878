// PublishPose: sending a radcal.pose_t, for users' bridges (a node that forwards ORB-SLAM3 or
// GNSS/INS poses onto LCM) and for tests.
//
// The publisher does not validate: it sends what it is given, bit for bit, so a bridge can see
// exactly what radcal will reject and why (the subscriber logs the reason). Build the message
// with MakePoseMessage() from a StampedPose, or fill a PoseMessage directly.
#pragma once

#include <string>

#include "radcal/core/result.hpp"
#include "radcal/lcm_pose/lcm_bus.hpp"
#include "radcal/lcm_pose/pose_message.hpp"

namespace radcal::lcm_pose {

/// Encodes and publishes one pose on `channel`. Errors: kIoError when LCM cannot send it.
Status PublishPose(LcmBus& bus, const std::string& channel, const PoseMessage& message);

}  // namespace radcal::lcm_pose
