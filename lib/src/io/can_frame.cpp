#include "radcal/io/can_frame.hpp"

#include <string>

namespace radcal::io {

bool IsValidCanFdLength(unsigned len) {
  if (len <= 8) return true;
  switch (len) {
    case 12:
    case 16:
    case 20:
    case 24:
    case 32:
    case 48:
    case 64:
      return true;
    default:
      return false;
  }
}

Status ValidateCanFrame(const CanFrame& frame) {
  const auto fail = [](std::string message) {
    return Error{ErrorCode::kInvalidArgument, std::move(message)};
  };
  const std::string len_text = std::to_string(frame.len);
  if (frame.error_frame) {
    if (frame.extended || frame.fd || frame.rtr) {
      return fail("an error frame is a classic frame without extended, FD or RTR flags");
    }
    if (frame.id > kCanEffMask) return fail("error class exceeds 29 bits");
    if (frame.len != kCanErrorFrameLen) {
      return fail("an error frame carries 8 data bytes, not " + len_text);
    }
  } else if (frame.extended) {
    if (frame.id > kCanEffMask) return fail("extended identifier exceeds 29 bits (0x1FFFFFFF)");
  } else if (frame.id > kCanSffMask) {
    return fail("standard identifier exceeds 11 bits (0x7FF)");
  }

  if (frame.fd) {
    if (frame.rtr) return fail("CAN FD has no remote frames");
    if (frame.fd_flags > (kCanFdBrs | kCanFdEsi | kCanFdFdf)) {
      return fail("CAN FD flags use only bits 0..2 (BRS=1, ESI=2, FDF=4)");
    }
    if (!IsValidCanFdLength(frame.len)) {
      return fail("CAN FD length " + len_text + " is not 0..8, 12, 16, 20, 24, 32, 48 or 64");
    }
    if (frame.len8_dlc != 0) return fail("len8_dlc applies to classic frames only");
    return Status::Ok();
  }
  if (frame.fd_flags != 0) return fail("flags apply to CAN FD frames only");
  if (frame.len > kCanMaxLen) return fail("classic CAN length " + len_text + " exceeds 8");
  if (frame.len8_dlc != 0) {
    if (frame.error_frame) return fail("error frames have no raw DLC");
    if (frame.len != kCanMaxLen || frame.len8_dlc < 9 || frame.len8_dlc > 15) {
      return fail("len8_dlc must be 9..15 and requires len 8");
    }
  }
  return Status::Ok();
}

}  // namespace radcal::io
