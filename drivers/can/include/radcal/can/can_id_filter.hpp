// CanIdFilter: which identifiers a CAN receiver asks the kernel to deliver.
//
// A vehicle bus carries hundreds of identifiers per second that the radar code never looks at;
// filtering in the kernel (SocketCAN CAN_RAW_FILTER) keeps them out of the process entirely. A
// filter passes a frame when the frame's identifier kind (11-bit standard or 29-bit extended)
// matches and `(frame.id & mask) == (id & mask)`. Remote requests and error frames never pass.
// An empty filter list means "every data frame".
#pragma once

#include <cstdint>

namespace radcal::can {

struct CanIdFilter {
  std::uint32_t id = 0;
  /// Bits of the identifier that must match; bits outside the identifier width are ignored.
  std::uint32_t mask = 0;
  bool extended = true;

  friend bool operator==(const CanIdFilter&, const CanIdFilter&) = default;
};

}  // namespace radcal::can
