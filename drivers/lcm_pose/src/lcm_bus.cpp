#include "radcal/lcm_pose/lcm_bus.hpp"

#include <lcm/lcm.h>

#include <cassert>
#include <limits>
#include <utility>

namespace radcal::lcm_pose {

Result<std::shared_ptr<LcmBus>> LcmBus::Open(const std::string& url) {
  lcm_t* lcm = lcm_create(url.empty() ? nullptr : url.c_str());
  if (lcm == nullptr) {
    return Error{ErrorCode::kInvalidArgument,
                 "LCM cannot open '" + (url.empty() ? std::string("(default URL)") : url) + "'"};
  }
  return std::shared_ptr<LcmBus>(new LcmBus(lcm, url));
}

LcmBus::~LcmBus() {
  assert(!handler_claimed_.load());
  lcm_destroy(lcm_);
}

Status LcmBus::Publish(const std::string& channel, const void* data, std::size_t size) {
  if (size > std::numeric_limits<unsigned int>::max() ||
      lcm_publish(lcm_, channel.c_str(), data, static_cast<unsigned int>(size)) != 0) {
    return Error{ErrorCode::kIoError,
                 "LCM publish of " + std::to_string(size) + " bytes on '" + channel + "' failed"};
  }
  return Status::Ok();
}

bool LcmBus::ClaimHandler() {
  bool expected = false;
  return handler_claimed_.compare_exchange_strong(expected, true);
}

void LcmBus::ReleaseHandler() {
  handler_claimed_.store(false);
}

}  // namespace radcal::lcm_pose
