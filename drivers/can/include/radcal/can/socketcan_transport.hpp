// SocketCanTransport: a live Linux SocketCAN interface (can0, vcan0, ...) as a CanTransport.
//
// A raw CAN socket (AF_CAN, SOCK_RAW, CAN_RAW) bound to one interface, opened non-blocking and
// waited on with poll(2), so that Receive honours its timeout and a caller can stop promptly.
//   - CAN_RAW_FD_FRAMES is enabled when fd_frames is set: the socket then delivers CAN FD frames
//     (struct canfd_frame) as well as classic ones (struct can_frame), told apart by their size.
//   - CAN_RAW_FILTER installs the configured identifier filters in the kernel (CanIdFilter).
//   - SO_TIMESTAMPNS makes the kernel attach its receive time to every frame; that time
//     (CLOCK_REALTIME, the clock candump logs) is the arrival stamp, free of the process's
//     scheduling delay.
// Frames the kernel hands over that io::ValidateCanFrame rejects (a misbehaving driver) are
// skipped and counted. Kernels built without CAN support refuse the socket with EAFNOSUPPORT;
// Open then reports kUnsupported and says which modules to load.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "radcal/can/can_id_filter.hpp"
#include "radcal/can/can_transport.hpp"
#include "radcal/core/result.hpp"

namespace radcal::can {

struct SocketCanOptions {
  /// Network interface name, 1..15 characters (IFNAMSIZ - 1).
  std::string interface = "can0";
  /// Also receive CAN FD frames (CAN_RAW_FD_FRAMES).
  bool fd_frames = true;
  /// Kernel filters; empty = every data frame. At most 512 (CAN_RAW_FILTER_MAX).
  std::vector<CanIdFilter> filters;

  bool IsValid(std::string* why = nullptr) const;
};

class SocketCanTransport final : public CanTransport {
 public:
  /// Opens and binds the socket. Errors: kInvalidArgument for invalid options; kUnsupported when
  /// the kernel has no SocketCAN ("SocketCAN is not available in this kernel (socket(AF_CAN):
  /// Address family not supported by protocol); load the can and can_raw modules ...") or no CAN
  /// FD; kNotFound for an unknown interface; kIoError for any other refusal, naming the call.
  static Result<std::unique_ptr<SocketCanTransport>> Open(const SocketCanOptions& options);

  ~SocketCanTransport() override;
  SocketCanTransport(const SocketCanTransport&) = delete;
  SocketCanTransport& operator=(const SocketCanTransport&) = delete;

  /// Errors: kIoError when poll or recvmsg fail (e.g. "can0 went down (Network is down)").
  Result<CanReception> Receive(Duration timeout) override;

  const std::string& interface() const { return interface_; }
  /// Frames skipped because they were not valid CAN frames.
  std::uint64_t invalid_frames() const { return invalid_frames_; }

 private:
  SocketCanTransport(int fd, std::string interface) : fd_(fd), interface_(std::move(interface)) {}

  int fd_;
  std::string interface_;
  std::uint64_t invalid_frames_ = 0;
};

}  // namespace radcal::can
