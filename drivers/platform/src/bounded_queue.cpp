#include "radcal/platform/bounded_queue.hpp"

namespace radcal::platform {

const char* ToString(OverflowPolicy policy) {
  switch (policy) {
    case OverflowPolicy::kDropOldest:
      return "drop-oldest";
    case OverflowPolicy::kWaitForRoom:
      return "wait-for-room";
  }
  return "unknown";
}

}  // namespace radcal::platform
