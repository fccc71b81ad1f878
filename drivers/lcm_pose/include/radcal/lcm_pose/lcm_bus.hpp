// LcmBus: one LCM instance (lcm_t), the connection that subscribers and publishers share.
//
// An LCM URL names a provider: udpm://239.255.76.67:7667?ttl=0 (UDP multicast, LCM's default and
// what other programs use), memq:// (an in-process queue: private to one instance, so a test's
// publisher and subscriber must use the same bus), file://log (replay of an lcm-logger file). The
// empty URL takes LCM's default: $LCM_DEFAULT_URL, else udpm://239.255.76.67:7667?ttl=0. UDP
// multicast needs a route for 239.0.0.0/8 (with ttl=0 the traffic stays on this host).
//
// Publishing is thread-safe. Dispatching incoming messages (lcm_handle) must happen on one thread
// only, so a bus has at most one handler: the PoseSubscriber that claims it (ClaimHandler).
#pragma once

#include <lcm/lcm.h>

#include <atomic>
#include <cstddef>
#include <memory>
#include <string>
#include <utility>

#include "radcal/core/result.hpp"

namespace radcal::lcm_pose {

class LcmBus {
 public:
  /// Errors: kInvalidArgument when LCM refuses the URL (unknown provider, malformed address, a
  /// multicast socket it cannot set up); LCM prints its own reason to stderr.
  static Result<std::shared_ptr<LcmBus>> Open(const std::string& url);

  LcmBus(const LcmBus&) = delete;
  LcmBus& operator=(const LcmBus&) = delete;
  ~LcmBus();

  /// Sends raw bytes on a channel (lcm_publish). Errors: kIoError (for udpm, e.g. no route).
  Status Publish(const std::string& channel, const void* data, std::size_t size);

  /// True for the first caller until ReleaseHandler(); the one thread that may dispatch.
  bool ClaimHandler();
  void ReleaseHandler();

  /// The URL as given ("" for LCM's default).
  const std::string& url() const { return url_; }
  lcm_t* get() const { return lcm_; }

 private:
  LcmBus(lcm_t* lcm, std::string url) : lcm_(lcm), url_(std::move(url)) {}

  lcm_t* lcm_;
  std::string url_;
  std::atomic<bool> handler_claimed_{false};
};

}  // namespace radcal::lcm_pose
