// CanFrame: one Classical CAN or CAN FD frame as SocketCAN delivers it, in plain fields.
//
// SocketCAN packs frame type flags into the top bits of can_id (CAN_EFF_FLAG, CAN_RTR_FLAG,
// CAN_ERR_FLAG) and keeps CAN FD flags in a separate byte. radcal spells each of these out so that
// code decoding radar CAN messages never masks bits by hand:
//   - id: the 11-bit standard or 29-bit extended identifier; for an error frame the 29-bit error
//     class (the bits below CAN_ERR_FLAG, linux/can/error.h);
//   - extended: 29-bit identifier (written with 8 hex digits). Error frames are also written with
//     8 digits but are not "extended": SocketCAN does not set CAN_EFF_FLAG on them;
//   - fd: a CAN FD frame; fd_flags is its flags nibble exactly as logged (CANFD_BRS = 1,
//     CANFD_ESI = 2, CANFD_FDF = 4; bit 3 is undefined). candump prints the flags byte, so newer
//     kernels log 4 or 5 (FDF set) and older ones 0 or 1 for the same kind of frame;
//   - rtr: a Classical CAN remote request; len is then the requested length and no data is sent;
//   - len: payload length in bytes (0..8 classic, 0..8/12/16/20/24/32/48/64 FD);
//   - len8_dlc: for a classic frame with len 8, the raw DLC 9..15 if the sender used one (the
//     bus carries 8 bytes either way); 0 otherwise;
//   - data: the payload; bytes at and beyond len are zero after parsing and ignored when writing.
#pragma once

#include <array>
#include <cstdint>

#include "radcal/core/result.hpp"

namespace radcal::io {

inline constexpr std::uint32_t kCanSffMask = 0x000007FFU;  // 11-bit standard identifier
inline constexpr std::uint32_t kCanEffMask = 0x1FFFFFFFU;  // 29-bit extended identifier
inline constexpr std::uint32_t kCanErrFlag = 0x20000000U;  // error frame marker in can_id
inline constexpr std::uint8_t kCanFdBrs = 0x1;             // bit rate switch
inline constexpr std::uint8_t kCanFdEsi = 0x2;             // error state indicator
inline constexpr std::uint8_t kCanFdFdf = 0x4;             // FD frame format (kernel >= 6.x)
inline constexpr std::uint8_t kCanMaxLen = 8;
inline constexpr std::uint8_t kCanFdMaxLen = 64;
inline constexpr std::uint8_t kCanErrorFrameLen = 8;  // CAN_ERR_DLC

struct CanFrame {
  std::uint32_t id = 0;
  bool extended = false;
  bool fd = false;
  bool rtr = false;
  bool error_frame = false;
  std::uint8_t fd_flags = 0;
  std::uint8_t len = 0;
  std::uint8_t len8_dlc = 0;
  std::array<std::uint8_t, 64> data{};

  friend bool operator==(const CanFrame&, const CanFrame&) = default;
};

/// True for the payload lengths a CAN FD DLC can express: 0..8, 12, 16, 20, 24, 32, 48, 64.
bool IsValidCanFdLength(unsigned len);

/// Checks that the fields describe a frame that can exist on a bus and in a candump log:
/// identifier range for its kind, payload length for its kind, flags only on FD frames and only
/// bits 0..2, no RTR on FD or error frames, error frames classic with 8 bytes, len8_dlc only
/// 9..15 with len 8 on classic frames. kInvalidArgument with a message saying which rule failed.
Status ValidateCanFrame(const CanFrame& frame);

}  // namespace radcal::io
