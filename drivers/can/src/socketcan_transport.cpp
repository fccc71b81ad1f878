#include "radcal/can/socketcan_transport.hpp"

#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/uio.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <ctime>
#include <utility>

#include "socketcan_frame.hpp"

namespace radcal::can {
namespace {

constexpr std::size_t kMaxInterfaceName = IFNAMSIZ - 1;
constexpr std::size_t kMaxFilters = 512;  // CAN_RAW_FILTER_MAX

std::string ErrnoText(int error) {
  return std::strerror(error);
}

Error SystemError(const std::string& what, int error) {
  return Error{ErrorCode::kIoError, what + ": " + ErrnoText(error)};
}

/// Closes the descriptor unless released: Open has many exits before the transport owns it.
class FdGuard {
 public:
  explicit FdGuard(int fd) : fd_(fd) {}
  ~FdGuard() {
    if (fd_ >= 0) ::close(fd_);
  }
  FdGuard(const FdGuard&) = delete;
  FdGuard& operator=(const FdGuard&) = delete;
  int get() const { return fd_; }
  int release() { return std::exchange(fd_, -1); }

 private:
  int fd_;
};

Timestamp RealtimeNow() {
  timespec now{};
  ::clock_gettime(CLOCK_REALTIME, &now);
  return Timestamp(std::int64_t{now.tv_sec} * 1'000'000'000 + now.tv_nsec);
}

}  // namespace

bool SocketCanOptions::IsValid(std::string* why) const {
  std::string problem;
  if (interface.empty() || interface.size() > kMaxInterfaceName) {
    problem = "interface name must have 1.." + std::to_string(kMaxInterfaceName) +
              " characters, got '" + interface + "'";
  } else if (interface.find_first_of(" \t/") != std::string::npos) {
    problem = "interface name '" + interface + "' contains a blank or '/'";
  } else if (filters.size() > kMaxFilters) {
    problem = std::to_string(filters.size()) + " filters exceed the kernel's limit of " +
              std::to_string(kMaxFilters);
  }
  if (why != nullptr) *why = problem;
  return problem.empty();
}

Result<std::unique_ptr<SocketCanTransport>> SocketCanTransport::Open(
    const SocketCanOptions& options) {
  if (std::string why; !options.IsValid(&why)) {
    return Error{ErrorCode::kInvalidArgument, "SocketCAN: " + why};
  }
  const std::string& name = options.interface;
  FdGuard fd(::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW));
  if (fd.get() < 0) {
    const int error = errno;
    if (error == EAFNOSUPPORT || error == EPROTONOSUPPORT) {
      return Error{
          ErrorCode::kUnsupported,
          "SocketCAN is not available in this kernel (socket(AF_CAN): " + ErrnoText(error) +
              "); load the can and can_raw modules (modprobe can_raw) or use a kernel "
              "built with CONFIG_CAN and CONFIG_CAN_RAW"};
    }
    return SystemError("socket(AF_CAN, SOCK_RAW, CAN_RAW) for " + name, error);
  }
  const unsigned index = ::if_nametoindex(name.c_str());
  if (index == 0) {
    const int error = errno;
    if (error == ENODEV || error == ENXIO) {
      return Error{ErrorCode::kNotFound, "no network interface '" + name +
                                             "' (create it with 'ip link add' or check the name "
                                             "with 'ip link')"};
    }
    return SystemError("if_nametoindex(" + name + ")", error);
  }
  if (options.fd_frames) {
    const int enable = 1;
    if (::setsockopt(fd.get(), SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &enable, sizeof(enable)) != 0) {
      const int error = errno;
      if (error == ENOPROTOOPT) {
        return Error{ErrorCode::kUnsupported,
                     "this kernel's CAN_RAW has no CAN FD support (CAN_RAW_FD_FRAMES: " +
                         ErrnoText(error) + ")"};
      }
      return SystemError("setsockopt(CAN_RAW_FD_FRAMES) on " + name, error);
    }
  }
  if (!options.filters.empty()) {
    const std::vector<can_filter> filters = internal::ToSocketCanFilters(options.filters);
    if (::setsockopt(fd.get(), SOL_CAN_RAW, CAN_RAW_FILTER, filters.data(),
                     static_cast<socklen_t>(filters.size() * sizeof(can_filter))) != 0) {
      return SystemError("setsockopt(CAN_RAW_FILTER) on " + name, errno);
    }
  }
  const int enable = 1;
  if (::setsockopt(fd.get(), SOL_SOCKET, SO_TIMESTAMPNS, &enable, sizeof(enable)) != 0) {
    return SystemError("setsockopt(SO_TIMESTAMPNS) on " + name, errno);
  }
  sockaddr_can address{};
  address.can_family = AF_CAN;
  address.can_ifindex = static_cast<int>(index);
  if (::bind(fd.get(), reinterpret_cast<const sockaddr*>(&address), sizeof(address)) != 0) {
    return SystemError("bind to CAN interface " + name, errno);
  }
  return std::unique_ptr<SocketCanTransport>(new SocketCanTransport(fd.release(), name));
}

SocketCanTransport::~SocketCanTransport() {
  ::close(fd_);
}

Result<CanReception> SocketCanTransport::Receive(Duration timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (true) {
    const auto left =
        std::chrono::ceil<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    pollfd waiter{fd_, POLLIN, 0};
    const int ready = ::poll(&waiter, 1, static_cast<int>(std::max<std::int64_t>(left.count(), 0)));
    if (ready < 0) {
      if (errno == EINTR) continue;
      return SystemError("poll on " + interface_, errno);
    }
    if (ready == 0) return CanReception{CanReception::Kind::kTimeout, {}};

    alignas(canfd_frame) std::uint8_t buffer[CANFD_MTU];
    alignas(cmsghdr) std::uint8_t control[CMSG_SPACE(sizeof(timespec))];
    iovec io_vector{buffer, sizeof(buffer)};
    msghdr message{};
    message.msg_iov = &io_vector;
    message.msg_iovlen = 1;
    message.msg_control = control;
    message.msg_controllen = sizeof(control);
    const ssize_t size = ::recvmsg(fd_, &message, MSG_DONTWAIT);
    if (size < 0) {
      const int error = errno;
      if (error == EINTR || error == EAGAIN || error == EWOULDBLOCK) continue;
      if (error == ENETDOWN || error == ENODEV) {
        return Error{ErrorCode::kIoError, interface_ + " went down (" + ErrnoText(error) + ")"};
      }
      return SystemError("recvmsg on " + interface_, error);
    }
    io::CanFrame frame;
    if (static_cast<std::size_t>(size) == CAN_MTU) {
      can_frame raw;
      std::memcpy(&raw, buffer, sizeof(raw));
      frame = internal::FromSocketCanFrame(raw);
    } else if (static_cast<std::size_t>(size) == CANFD_MTU) {
      canfd_frame raw;
      std::memcpy(&raw, buffer, sizeof(raw));
      frame = internal::FromSocketCanFdFrame(raw);
    } else {
      ++invalid_frames_;
      continue;
    }
    if (!io::ValidateCanFrame(frame).ok()) {
      ++invalid_frames_;
      continue;
    }
    Timestamp stamp = RealtimeNow();
    for (cmsghdr* header = CMSG_FIRSTHDR(&message); header != nullptr;
         header = CMSG_NXTHDR(&message, header)) {
      if (header->cmsg_level == SOL_SOCKET && header->cmsg_type == SCM_TIMESTAMPNS) {
        timespec kernel_time{};
        std::memcpy(&kernel_time, CMSG_DATA(header), sizeof(kernel_time));
        stamp = Timestamp(std::int64_t{kernel_time.tv_sec} * 1'000'000'000 + kernel_time.tv_nsec);
      }
    }
    return CanReception{CanReception::Kind::kFrame, {stamp, interface_, frame}};
  }
}

}  // namespace radcal::can
