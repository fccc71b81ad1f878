#include "radcal/serial/serial_port.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/stat.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cassert>
#include <cerrno>
#include <system_error>
#include <utility>

#include "radcal/platform/ppoll_timeout.hpp"

namespace radcal::serial {
namespace {

struct BaudSpeed {
  std::uint32_t baud;
  speed_t speed;
};

// Every rate <termios.h> names on Linux, ascending (B0 means hang up and is not a rate).
constexpr BaudSpeed kBaudSpeeds[] = {
    {50, B50},           {75, B75},           {110, B110},         {134, B134},
    {150, B150},         {200, B200},         {300, B300},         {600, B600},
    {1200, B1200},       {1800, B1800},       {2400, B2400},       {4800, B4800},
    {9600, B9600},       {19200, B19200},     {38400, B38400},     {57600, B57600},
    {115200, B115200},   {230400, B230400},   {460800, B460800},   {500000, B500000},
    {576000, B576000},   {921600, B921600},   {1000000, B1000000}, {1152000, B1152000},
    {1500000, B1500000}, {2000000, B2000000}, {2500000, B2500000}, {3000000, B3000000},
    {3500000, B3500000}, {4000000, B4000000},
};

const BaudSpeed* FindBaud(std::uint32_t baud) {
  const auto* it = std::find_if(std::begin(kBaudSpeeds), std::end(kBaudSpeeds),
                                [baud](const BaudSpeed& b) { return b.baud == baud; });
  return it == std::end(kBaudSpeeds) ? nullptr : it;
}

std::string ErrnoText(int err) {
  return std::generic_category().message(err);
}

Error PathError(ErrorCode code, const std::string& path, const std::string& what) {
  return Error{code, "'" + path + "': " + what};
}

Error ErrnoError(const std::string& path, const std::string& operation, int err) {
  return PathError(ErrorCode::kIoError, path, operation + " failed: " + ErrnoText(err));
}

// Closes a descriptor on every early return of Open().
class FdGuard {
 public:
  explicit FdGuard(int fd) : fd_(fd) {}
  FdGuard(const FdGuard&) = delete;
  FdGuard& operator=(const FdGuard&) = delete;
  ~FdGuard() {
    if (fd_ >= 0) ::close(fd_);
  }
  int get() const { return fd_; }
  int release() { return std::exchange(fd_, -1); }

 private:
  int fd_;
};

}  // namespace

const std::vector<std::uint32_t>& SupportedBaudRates() {
  static const std::vector<std::uint32_t> rates = [] {
    std::vector<std::uint32_t> out;
    for (const BaudSpeed& b : kBaudSpeeds) out.push_back(b.baud);
    return out;
  }();
  return rates;
}

bool IsSupportedBaudRate(std::uint32_t baud) {
  return FindBaud(baud) != nullptr;
}

bool SerialPortOptions::IsValid(std::string* error) const {
  if (IsSupportedBaudRate(baud_rate)) return true;
  if (error != nullptr) {
    *error = "baud rate " + std::to_string(baud_rate) +
             " is not a standard termios rate (supported: " +
             std::to_string(SupportedBaudRates().front()) + " ... " +
             std::to_string(SupportedBaudRates().back()) + " in the B* steps, e.g. 115200, 921600)";
  }
  return false;
}

Result<SerialPort> SerialPort::Open(const std::string& path, const SerialPortOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) return PathError(ErrorCode::kInvalidArgument, path, why);
  const speed_t speed = FindBaud(options.baud_rate)->speed;

  FdGuard fd(::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC));
  if (fd.get() < 0) {
    const int err = errno;
    if (err == ENOENT || err == ENODEV || err == ENXIO) {
      return PathError(ErrorCode::kNotFound, path, "open failed: " + ErrnoText(err));
    }
    std::string what = "open failed: " + ErrnoText(err);
    if (err == EACCES) what += " (serial ports usually need membership of the 'dialout' group)";
    if (err == EBUSY) what += " (another program holds the port in exclusive mode)";
    return PathError(ErrorCode::kIoError, path, what);
  }
  if (::isatty(fd.get()) == 0) {
    return PathError(ErrorCode::kInvalidArgument, path, "not a terminal device");
  }
  struct stat st {};
  if (::fstat(fd.get(), &st) != 0) return ErrnoError(path, "fstat", errno);
  if (options.exclusive && ::ioctl(fd.get(), TIOCEXCL) != 0) {
    return ErrnoError(path, "ioctl(TIOCEXCL)", errno);
  }

  termios tio{};
  if (::tcgetattr(fd.get(), &tio) != 0) return ErrnoError(path, "tcgetattr", errno);
  ::cfmakeraw(&tio);
  tio.c_cflag &= ~static_cast<tcflag_t>(CSIZE | PARENB | CSTOPB | CRTSCTS);
  tio.c_cflag |= CS8 | CLOCAL | CREAD;
  // cfmakeraw clears IXON but leaves IXOFF/IXANY: no software flow control in either direction.
  tio.c_iflag &= ~static_cast<tcflag_t>(IXON | IXOFF | IXANY);
  tio.c_cc[VMIN] = 0;
  tio.c_cc[VTIME] = 0;
  if (::cfsetispeed(&tio, speed) != 0 || ::cfsetospeed(&tio, speed) != 0) {
    return ErrnoError(path, "cfsetspeed(" + std::to_string(options.baud_rate) + ")", errno);
  }
  if (::tcsetattr(fd.get(), TCSANOW, &tio) != 0) return ErrnoError(path, "tcsetattr", errno);
  // tcsetattr succeeds when ANY of the changes took: read back what the driver accepted.
  termios applied{};
  if (::tcgetattr(fd.get(), &applied) != 0) return ErrnoError(path, "tcgetattr", errno);
  if (::cfgetispeed(&applied) != speed || ::cfgetospeed(&applied) != speed) {
    return PathError(ErrorCode::kIoError, path,
                     "the driver did not accept " + std::to_string(options.baud_rate) + " baud");
  }
  if ((applied.c_cflag & CSIZE) != CS8 || (applied.c_lflag & ICANON) != 0) {
    return PathError(ErrorCode::kIoError, path, "the driver did not accept raw 8N1 mode");
  }
  if (::tcflush(fd.get(), TCIFLUSH) != 0) return ErrnoError(path, "tcflush", errno);

  return SerialPort(fd.release(), path, options.baud_rate, options.exclusive, st.st_rdev);
}

SerialPort::SerialPort(int fd, std::string path, std::uint32_t baud_rate, bool exclusive,
                       dev_t device)
    : fd_(fd),
      path_(std::move(path)),
      baud_rate_(baud_rate),
      exclusive_(exclusive),
      device_(device) {}

SerialPort::SerialPort(SerialPort&& other) noexcept
    : fd_(std::exchange(other.fd_, -1)),
      path_(std::move(other.path_)),
      baud_rate_(other.baud_rate_),
      exclusive_(other.exclusive_),
      device_(other.device_) {}

SerialPort& SerialPort::operator=(SerialPort&& other) noexcept {
  if (this != &other) {
    SerialPort discarded(std::move(*this));
    fd_ = std::exchange(other.fd_, -1);
    path_ = std::move(other.path_);
    baud_rate_ = other.baud_rate_;
    exclusive_ = other.exclusive_;
    device_ = other.device_;
  }
  return *this;
}

SerialPort::~SerialPort() {
  if (fd_ < 0) return;
  // Exclusive mode belongs to the terminal, not to this descriptor: if another descriptor keeps
  // the terminal open, the flag would outlive this port and refuse our own reopen. On a vanished
  // device the ioctl fails, which is fine.
  if (exclusive_) ::ioctl(fd_, TIOCNXCL);
  ::close(fd_);
}

Result<WaitResult> SerialPort::Wait(Duration timeout, const platform::StopSignal* stop) const {
  assert(fd_ >= 0);
  assert(timeout >= Duration(0));
  const auto deadline = platform::DeadlineAfter(timeout);
  for (;;) {
    // A negative descriptor is ignored by ppoll: without a stop signal the second slot is unused.
    pollfd fds[2] = {{fd_, POLLIN, 0}, {stop != nullptr ? stop->fd() : -1, POLLIN, 0}};
    const timespec ts = platform::PpollTimeout(deadline);
    const int n = ::ppoll(fds, 2, &ts, nullptr);
    if (n < 0) {
      const int err = errno;
      if (err == EINTR) continue;
      return ErrnoError(path_, "ppoll", err);
    }
    if ((fds[1].revents & POLLIN) != 0) return WaitResult::kStopped;
    if (n == 0) return WaitResult::kTimeout;
    const short revents = fds[0].revents;
    if ((revents & POLLNVAL) != 0) {
      return PathError(ErrorCode::kIoError, path_, "descriptor no longer valid (POLLNVAL)");
    }
    if ((revents & (POLLHUP | POLLERR)) != 0) {
      // Hung up or failed: hand out what is still queued first, then report the loss. On a
      // hung-up terminal FIONREAD itself fails with EIO.
      int queued = 0;
      if (::ioctl(fd_, FIONREAD, &queued) != 0) {
        const int err = errno;
        return PathError(ErrorCode::kIoError, path_, "device hung up (" + ErrnoText(err) + ")");
      }
      if (queued > 0) return WaitResult::kReadable;
      return PathError(ErrorCode::kIoError, path_,
                       (revents & POLLHUP) != 0 ? "device hung up (POLLHUP)"
                                                : "device reported an error (POLLERR)");
    }
    if ((revents & POLLIN) != 0) return WaitResult::kReadable;
  }
}

Result<std::size_t> SerialPort::ReadAvailable(std::span<std::uint8_t> buffer) const {
  assert(fd_ >= 0);
  assert(!buffer.empty());
  for (;;) {
    const ssize_t n = ::read(fd_, buffer.data(), buffer.size());
    if (n >= 0) return static_cast<std::size_t>(n);
    const int err = errno;
    if (err == EINTR) continue;
    if (err == EAGAIN || err == EWOULDBLOCK) return std::size_t{0};
    return ErrnoError(path_, "read", err);
  }
}

Status SerialPort::CheckPathStillNamesDevice() const {
  struct stat st {};
  if (::stat(path_.c_str(), &st) != 0) {
    const int err = errno;
    if (err == ENOENT || err == ENOTDIR) {
      return PathError(ErrorCode::kNotFound, path_, "device path no longer exists");
    }
    return ErrnoError(path_, "stat", err);
  }
  if (!S_ISCHR(st.st_mode) || st.st_rdev != device_) {
    return PathError(ErrorCode::kIoError, path_, "path now names another device than the open one");
  }
  return Status::Ok();
}

}  // namespace radcal::serial
