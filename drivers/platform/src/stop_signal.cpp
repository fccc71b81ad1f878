#include "radcal/platform/stop_signal.hpp"

#include <poll.h>
#include <sys/eventfd.h>
#include <unistd.h>

#include <cassert>
#include <cerrno>
#include <cstdint>
#include <system_error>
#include <utility>

#include "radcal/platform/ppoll_timeout.hpp"

namespace radcal::platform {

Result<StopSignal> StopSignal::Create() {
  const int fd = ::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
  if (fd < 0) {
    const int err = errno;
    return Error{ErrorCode::kIoError,
                 "stop signal: eventfd failed: " + std::generic_category().message(err)};
  }
  return StopSignal(fd);
}

StopSignal::StopSignal(StopSignal&& other) noexcept : fd_(std::exchange(other.fd_, -1)) {}

StopSignal& StopSignal::operator=(StopSignal&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = std::exchange(other.fd_, -1);
  }
  return *this;
}

StopSignal::~StopSignal() {
  if (fd_ >= 0) ::close(fd_);
}

void StopSignal::Raise() const noexcept {
  assert(fd_ >= 0);
  const std::uint64_t one = 1;
  // The counter is never read, so it stays non-zero (readable) from here on. The write can only
  // fail with EAGAIN once the counter nears 2^64, when the eventfd is readable anyway.
  [[maybe_unused]] const ssize_t written = ::write(fd_, &one, sizeof(one));
}

bool StopSignal::raised() const {
  return WaitFor(Duration(0));
}

bool StopSignal::WaitFor(Duration timeout) const {
  assert(fd_ >= 0);
  assert(timeout >= Duration(0));
  const auto deadline = DeadlineAfter(timeout);
  for (;;) {
    pollfd pfd{fd_, POLLIN, 0};
    const timespec ts = PpollTimeout(deadline);
    const int n = ::ppoll(&pfd, 1, &ts, nullptr);
    if (n > 0) return true;
    if (n == 0) return false;
    // EINTR: wait again for the rest. Any other error means a broken descriptor, a programmer
    // error, since this object owns it.
    assert(errno == EINTR);
  }
}

}  // namespace radcal::platform
