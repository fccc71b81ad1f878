#include "control_client.hpp"

#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>

#include "radcal/platform/ppoll_timeout.hpp"

namespace radcal::control {
namespace {

// A reply larger than this is no reply of radcald's (a status of a few radars is a few KiB).
constexpr std::size_t kMaxReplyBytes = 16 * 1024 * 1024;

Error OsFailure(const std::filesystem::path& path, const std::string& step, int error_number) {
  std::string message = path.string() + ": " + step + ": " + std::strerror(error_number);
  if (error_number == ENOENT || error_number == ECONNREFUSED) {
    message += " (is radcald running, with this runtime directory?)";
  } else if (error_number == EACCES) {
    message += " (root, radcald's user and the socket's group may connect)";
  }
  return Error{error_number == ENOENT ? ErrorCode::kNotFound : ErrorCode::kIoError, message};
}

class Socket {
 public:
  explicit Socket(int fd) : fd_(fd) {}
  Socket(const Socket&) = delete;
  Socket& operator=(const Socket&) = delete;
  ~Socket() {
    if (fd_ >= 0) ::close(fd_);
  }
  int fd() const { return fd_; }

 private:
  int fd_;
};

// Waits until `fd` is ready for `events`; false at the deadline.
bool WaitFor(int fd, short events, std::chrono::steady_clock::time_point deadline) {
  while (true) {
    pollfd poll_fd{fd, events, 0};
    const timespec timeout = platform::PpollTimeout(deadline);
    const int ready = ::ppoll(&poll_fd, 1, &timeout, nullptr);
    if (ready < 0 && errno == EINTR) continue;
    return ready > 0;
  }
}

}  // namespace

Result<nlohmann::json> Request(const std::filesystem::path& socket_path,
                               const nlohmann::json& request, Duration timeout) {
  const auto deadline = platform::DeadlineAfter(timeout);
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  const std::string path = socket_path.string();
  if (path.empty() || path.size() >= sizeof(address.sun_path)) {
    return Error{ErrorCode::kInvalidArgument, path + ": too long for a Unix socket path"};
  }
  std::memcpy(address.sun_path, path.c_str(), path.size() + 1);
  const Socket socket(::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0));
  if (socket.fd() < 0) return OsFailure(socket_path, "socket", errno);
  // A local connect completes at once or fails: it needs no deadline of its own.
  if (::connect(socket.fd(), reinterpret_cast<const sockaddr*>(&address), sizeof(address)) != 0) {
    return OsFailure(socket_path, "connect", errno);
  }
  const std::string line = request.dump() + "\n";
  std::size_t written = 0;
  while (written < line.size()) {
    if (!WaitFor(socket.fd(), POLLOUT, deadline)) {
      return Error{ErrorCode::kIoError, path + ": the request was not taken in time"};
    }
    const ssize_t n = ::send(socket.fd(), line.data() + written, line.size() - written,
                             MSG_NOSIGNAL | MSG_DONTWAIT);
    if (n < 0 && (errno == EINTR || errno == EAGAIN)) continue;
    // The daemon may refuse the peer and close at once: its reply is still there to be read.
    if (n < 0) break;
    written += static_cast<std::size_t>(n);
  }
  std::string reply;
  while (reply.find('\n') == std::string::npos) {
    if (!WaitFor(socket.fd(), POLLIN, deadline)) {
      return Error{ErrorCode::kIoError, path + ": no reply in time"};
    }
    char chunk[4096];
    const ssize_t n = ::recv(socket.fd(), chunk, sizeof(chunk), MSG_DONTWAIT);
    if (n < 0 && (errno == EINTR || errno == EAGAIN)) continue;
    if (n < 0) return OsFailure(socket_path, "read the reply", errno);
    if (n == 0) return Error{ErrorCode::kIoError, path + ": the daemon closed without a reply"};
    reply.append(chunk, static_cast<std::size_t>(n));
    if (reply.size() > kMaxReplyBytes) {
      return Error{ErrorCode::kParseError, path + ": the reply is implausibly long"};
    }
  }
  reply.resize(reply.find('\n'));
  nlohmann::json parsed = nlohmann::json::parse(reply, nullptr, false);
  if (!parsed.is_object()) {
    return Error{ErrorCode::kParseError, path + ": the reply is no JSON object"};
  }
  return parsed;
}

}  // namespace radcal::control
