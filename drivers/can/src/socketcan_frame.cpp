#include "socketcan_frame.hpp"

#include <algorithm>

namespace radcal::can::internal {
namespace {

void SetIdentifier(canid_t can_id, io::CanFrame& frame) {
  if ((can_id & CAN_ERR_FLAG) != 0) {
    frame.error_frame = true;
    frame.id = can_id & CAN_ERR_MASK;
  } else if ((can_id & CAN_EFF_FLAG) != 0) {
    frame.extended = true;
    frame.id = can_id & CAN_EFF_MASK;
  } else {
    frame.id = can_id & CAN_SFF_MASK;
  }
}

}  // namespace

io::CanFrame FromSocketCanFrame(const can_frame& raw) {
  io::CanFrame frame;
  SetIdentifier(raw.can_id, frame);
  frame.rtr = (raw.can_id & CAN_RTR_FLAG) != 0 && !frame.error_frame;
  frame.len = raw.len;
  if (raw.len == CAN_MAX_DLEN && raw.len8_dlc > CAN_MAX_DLEN && raw.len8_dlc <= CAN_MAX_RAW_DLC) {
    frame.len8_dlc = raw.len8_dlc;
  }
  if (!frame.rtr) {
    std::copy_n(raw.data, std::min<std::size_t>(raw.len, CAN_MAX_DLEN), frame.data.begin());
  }
  return frame;
}

io::CanFrame FromSocketCanFdFrame(const canfd_frame& raw) {
  io::CanFrame frame;
  SetIdentifier(raw.can_id, frame);
  frame.fd = true;
  frame.fd_flags = raw.flags & (CANFD_BRS | CANFD_ESI | CANFD_FDF);
  frame.len = raw.len;
  std::copy_n(raw.data, std::min<std::size_t>(raw.len, CANFD_MAX_DLEN), frame.data.begin());
  return frame;
}

std::vector<can_filter> ToSocketCanFilters(std::span<const CanIdFilter> filters) {
  std::vector<can_filter> raw;
  raw.reserve(filters.size());
  for (const CanIdFilter& filter : filters) {
    const canid_t id_mask = filter.extended ? CAN_EFF_MASK : CAN_SFF_MASK;
    can_filter entry{};
    entry.can_id = (filter.id & id_mask) | (filter.extended ? CAN_EFF_FLAG : 0U);
    entry.can_mask = (filter.mask & id_mask) | CAN_EFF_FLAG | CAN_RTR_FLAG;
    raw.push_back(entry);
  }
  return raw;
}

}  // namespace radcal::can::internal
