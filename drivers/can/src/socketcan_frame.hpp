// Conversions between SocketCAN's kernel structures and radcal's plain types, kept apart from the
// socket code so that tests can check them on a kernel without CAN.
#pragma once

#include <linux/can.h>

#include <span>
#include <vector>

#include "radcal/can/can_id_filter.hpp"
#include "radcal/io/can_frame.hpp"

namespace radcal::can::internal {

/// A classic frame (CAN_MTU bytes read): flags out of can_id, len8_dlc kept for len 8 only.
io::CanFrame FromSocketCanFrame(const can_frame& raw);

/// A CAN FD frame (CANFD_MTU bytes read): fd_flags are the low three bits of `flags`.
io::CanFrame FromSocketCanFdFrame(const canfd_frame& raw);

/// Kernel filters: identifier kind and RTR are part of every mask, so that an extended filter
/// never passes a standard frame and remote requests never pass.
std::vector<can_filter> ToSocketCanFilters(std::span<const CanIdFilter> filters);

}  // namespace radcal::can::internal
