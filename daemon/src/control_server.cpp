#include "radcal/daemon/control_server.hpp"

#include <fcntl.h>
#include <poll.h>
#include <spdlog/spdlog.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <string>
#include <system_error>
#include <utility>

#include "radcal/io/atomic_file.hpp"
#include "radcal/platform/ppoll_timeout.hpp"

namespace radcal::daemon {

struct ControlServer::Client {
  int fd = -1;
  PeerIdentity peer;
  std::string buffer;
  std::chrono::steady_clock::time_point last_activity;

  ~Client() {
    if (fd >= 0) ::close(fd);
  }
};

namespace {

constexpr std::size_t kReadChunk = 4096;

Result<sockaddr_un> UnixAddress(const std::filesystem::path& path) {
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  const std::string text = path.string();
  if (text.empty() || text.size() >= sizeof(address.sun_path)) {
    return Error{ErrorCode::kInvalidArgument, text + ": a Unix socket path must have 1 to " +
                                                  std::to_string(sizeof(address.sun_path) - 1) +
                                                  " characters"};
  }
  std::memcpy(address.sun_path, text.c_str(), text.size() + 1);
  return address;
}

// Whether a server answers on `address`: a stale socket (a daemon that was killed) refuses.
bool SomeoneListens(const sockaddr_un& address) {
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return false;
  const bool connected =
      ::connect(fd, reinterpret_cast<const sockaddr*>(&address), sizeof(address)) == 0;
  ::close(fd);
  return connected;
}

// Removes a socket left by a daemon that did not stop cleanly; anything else at the path stays.
Status RemoveStaleSocket(const std::filesystem::path& path, const sockaddr_un& address) {
  struct stat info {};
  if (::lstat(path.c_str(), &info) != 0) {
    return errno == ENOENT ? Status::Ok() : io::OsError(path, "stat", errno);
  }
  if (!S_ISSOCK(info.st_mode)) {
    return Error{ErrorCode::kFailedPrecondition, path.string() + ": exists and is no socket"};
  }
  if (SomeoneListens(address)) {
    return Error{ErrorCode::kFailedPrecondition,
                 path.string() + ": another server is listening on it (a second radcald?)"};
  }
  spdlog::info("control: removing the stale socket {}", path.string());
  if (::unlink(path.c_str()) != 0) return io::OsError(path, "remove the stale socket", errno);
  return Status::Ok();
}

PeerIdentity PeerOf(int fd) {
  PeerIdentity peer;
  ucred credentials{};
  socklen_t length = sizeof(credentials);
  if (::getsockopt(fd, SOL_SOCKET, SO_PEERCRED, &credentials, &length) == 0) {
    peer.pid = credentials.pid;
    peer.uid = credentials.uid;
    peer.gid = credentials.gid;
  } else {
    // Without credentials nobody is known: an identity that only the group check could pass,
    // with a group no one has.
    peer.uid = static_cast<uid_t>(-1);
    peer.gid = static_cast<gid_t>(-1);
  }
  std::vector<gid_t> groups(64);
  socklen_t bytes = static_cast<socklen_t>(groups.size() * sizeof(gid_t));
  if (::getsockopt(fd, SOL_SOCKET, SO_PEERGROUPS, groups.data(), &bytes) != 0 && errno == ERANGE) {
    groups.resize(bytes / sizeof(gid_t));
    bytes = static_cast<socklen_t>(groups.size() * sizeof(gid_t));
    if (::getsockopt(fd, SOL_SOCKET, SO_PEERGROUPS, groups.data(), &bytes) != 0) bytes = 0;
  }
  groups.resize(bytes / sizeof(gid_t));
  peer.groups = std::move(groups);
  return peer;
}

// Writes all of `data` within `deadline`, or gives up (the client does not read, or stop).
bool WriteAll(int fd, const std::string& data, std::chrono::steady_clock::time_point deadline,
              const platform::StopSignal& stop) {
  std::size_t written = 0;
  while (written < data.size()) {
    const ssize_t n = ::send(fd, data.data() + written, data.size() - written, MSG_NOSIGNAL);
    if (n > 0) {
      written += static_cast<std::size_t>(n);
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK) return false;
    pollfd fds[2] = {{fd, POLLOUT, 0}, {stop.fd(), POLLIN, 0}};
    const timespec timeout = platform::PpollTimeout(deadline);
    const int ready = ::ppoll(fds, 2, &timeout, nullptr);
    if (ready < 0 && errno == EINTR) continue;
    if (ready <= 0 || (fds[1].revents & POLLIN) != 0) return false;
  }
  return true;
}

nlohmann::json ErrorReply(const std::string& message) {
  return nlohmann::json{{"ok", false}, {"error", message}};
}

}  // namespace

bool IsPeerAllowed(const PeerIdentity& peer, uid_t daemon_uid, gid_t socket_gid) {
  if (peer.uid == 0 || peer.uid == daemon_uid || peer.gid == socket_gid) return true;
  return std::find(peer.groups.begin(), peer.groups.end(), socket_gid) != peer.groups.end();
}

Result<std::unique_ptr<ControlServer>> ControlServer::Start(ControlServerOptions options,
                                                            Handler handler) {
  const std::filesystem::path& path = options.socket_path;
  Result<sockaddr_un> address = UnixAddress(path);
  if (!address.ok()) return address.error();
  std::error_code error;
  std::filesystem::create_directories(path.parent_path(), error);
  if (error) return io::OsError(path.parent_path(), "create the folder", error.value());
  if (Status removed = RemoveStaleSocket(path, *address); !removed.ok()) return removed.error();

  Result<platform::StopSignal> stop = platform::StopSignal::Create();
  if (!stop.ok()) return stop.error();
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) return io::OsError(path, "socket", errno);
  // Until the chmod below the file has the umask's mode: at most the owner can write it then,
  // which is never more than 0660 allows.
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&*address), sizeof(*address)) != 0) {
    const int bind_errno = errno;
    ::close(fd);
    return io::OsError(path, "bind", bind_errno);
  }
  struct stat info {};
  if (::chmod(path.c_str(), 0660) != 0 || ::stat(path.c_str(), &info) != 0 ||
      ::listen(fd, 16) != 0) {
    const int setup_errno = errno;
    ::close(fd);
    ::unlink(path.c_str());
    return io::OsError(path, "set up the socket", setup_errno);
  }
  std::unique_ptr<ControlServer> server(
      new ControlServer(std::move(options), std::move(handler), fd, info.st_gid, std::move(*stop)));
  server->thread_ = std::thread([raw = server.get()] { raw->Serve(); });
  spdlog::info("control: listening on {} (mode 0660, group {})", server->socket_path().string(),
               info.st_gid);
  return server;
}

ControlServer::ControlServer(ControlServerOptions options, Handler handler, int listen_fd,
                             gid_t socket_gid, platform::StopSignal stop)
    : options_(std::move(options)),
      handler_(std::move(handler)),
      listen_fd_(listen_fd),
      socket_gid_(socket_gid),
      daemon_uid_(::geteuid()),
      stop_(std::move(stop)) {}

ControlServer::~ControlServer() {
  Stop();
  clients_.clear();
  ::close(listen_fd_);
  ::unlink(options_.socket_path.c_str());
}

void ControlServer::Stop() {
  stop_.Raise();
  const std::lock_guard lock(join_mutex_);
  if (thread_.joinable()) thread_.join();
}

ControlServerCounters ControlServer::counters() const {
  const std::lock_guard lock(counters_mutex_);
  return counters_;
}

void ControlServer::Count(std::uint64_t ControlServerCounters::*counter) {
  const std::lock_guard lock(counters_mutex_);
  ++(counters_.*counter);
}

void ControlServer::Serve() {
  std::vector<pollfd> fds;
  while (true) {
    fds.clear();
    fds.push_back({stop_.fd(), POLLIN, 0});
    fds.push_back({listen_fd_, POLLIN, 0});
    auto next_idle = std::chrono::steady_clock::time_point::max();
    for (const auto& client : clients_) {
      fds.push_back({client->fd, POLLIN, 0});
      next_idle = std::min(next_idle, client->last_activity + options_.idle_timeout);
    }
    const timespec timeout = platform::PpollTimeout(next_idle);
    const bool forever = next_idle == std::chrono::steady_clock::time_point::max();
    const int ready = ::ppoll(fds.data(), fds.size(), forever ? nullptr : &timeout, nullptr);
    if (ready < 0 && errno != EINTR) {
      spdlog::error("control: ppoll: {}; the control socket stops", std::strerror(errno));
      break;
    }
    if ((fds[0].revents & POLLIN) != 0) break;
    const auto now = std::chrono::steady_clock::now();
    // Clients first, in the order they connected; closed ones are removed after the pass.
    std::vector<bool> keep(clients_.size(), true);
    for (std::size_t i = 0; i < clients_.size(); ++i) {
      Client& client = *clients_[i];
      if (fds[i + 2].revents != 0) {
        keep[i] = ReadFrom(&client);
      } else if (now - client.last_activity >= options_.idle_timeout) {
        Count(&ControlServerCounters::idle_drops);
        spdlog::info("control: pid {} idle for {:.0f} s, disconnected", client.peer.pid,
                     ToSeconds(options_.idle_timeout));
        keep[i] = false;
      }
    }
    std::size_t kept = 0;
    for (std::size_t i = 0; i < clients_.size(); ++i) {
      if (keep[i]) clients_[kept++] = std::move(clients_[i]);
    }
    clients_.resize(kept);
    if ((fds[1].revents & POLLIN) != 0) Accept();
  }
  clients_.clear();
}

void ControlServer::Accept() {
  while (true) {
    const int fd = ::accept4(listen_fd_, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
    if (fd < 0) {
      if (errno == EINTR) continue;
      if (errno != EAGAIN && errno != EWOULDBLOCK) {
        spdlog::warn("control: accept: {}", std::strerror(errno));
      }
      return;
    }
    auto client = std::make_unique<Client>();
    client->fd = fd;
    client->peer = PeerOf(fd);
    client->last_activity = std::chrono::steady_clock::now();
    Count(&ControlServerCounters::connections);
    if (!IsPeerAllowed(client->peer, daemon_uid_, socket_gid_)) {
      Count(&ControlServerCounters::refused_peers);
      spdlog::warn(
          "control: refused pid {} (uid {}, gid {}): neither root, the daemon's uid {} nor in "
          "the socket's group {}",
          client->peer.pid, client->peer.uid, client->peer.gid, daemon_uid_, socket_gid_);
      Reply(client.get(), ErrorReply("permission denied: uid " + std::to_string(client->peer.uid) +
                                     " may not control radcald"));
      continue;
    }
    if (clients_.size() >= options_.max_clients) DropClosedClients();
    if (clients_.size() >= options_.max_clients) {
      Count(&ControlServerCounters::too_many_clients);
      spdlog::warn("control: refused pid {}: {} clients are connected already", client->peer.pid,
                   clients_.size());
      Reply(client.get(), ErrorReply("too many clients connected; try again"));
      continue;
    }
    clients_.push_back(std::move(client));
  }
}

void ControlServer::DropClosedClients() {
  std::erase_if(clients_, [](const std::unique_ptr<Client>& client) {
    char byte;
    return ::recv(client->fd, &byte, 1, MSG_PEEK | MSG_DONTWAIT) == 0;
  });
}

bool ControlServer::ReadFrom(Client* client) {
  char chunk[kReadChunk];
  const ssize_t n = ::recv(client->fd, chunk, sizeof(chunk), 0);
  if (n < 0) return errno == EINTR || errno == EAGAIN || errno == EWOULDBLOCK;
  if (n == 0) return false;  // the client closed its end
  client->last_activity = std::chrono::steady_clock::now();
  client->buffer.append(chunk, static_cast<std::size_t>(n));
  std::size_t newline;
  while ((newline = client->buffer.find('\n')) != std::string::npos) {
    const std::string line = client->buffer.substr(0, newline);
    client->buffer.erase(0, newline + 1);
    if (line.size() > options_.max_request_bytes) return RefuseOversize(client);
    Count(&ControlServerCounters::requests);
    const nlohmann::json request = nlohmann::json::parse(line, nullptr, false);
    if (!request.is_object()) {
      Count(&ControlServerCounters::bad_requests);
      spdlog::warn("control: pid {} sent a line that is no JSON object; disconnected",
                   client->peer.pid);
      Reply(client, ErrorReply("a request is one JSON object on one line"));
      return false;
    }
    if (!Reply(client, handler_(request))) return false;
  }
  if (client->buffer.size() > options_.max_request_bytes) return RefuseOversize(client);
  return true;
}

bool ControlServer::RefuseOversize(Client* client) {
  Count(&ControlServerCounters::oversize_requests);
  spdlog::warn("control: pid {} sent a request longer than {} bytes; disconnected",
               client->peer.pid, options_.max_request_bytes);
  Reply(client,
        ErrorReply("request longer than " + std::to_string(options_.max_request_bytes) + " bytes"));
  return false;
}

bool ControlServer::Reply(Client* client, const nlohmann::json& reply) {
  // Replies may carry strings from anywhere (a source's error text): replace invalid UTF-8
  // rather than throw.
  const std::string line =
      reply.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
  if (WriteAll(client->fd, line, platform::DeadlineAfter(options_.write_timeout), stop_)) {
    return true;
  }
  Count(&ControlServerCounters::write_failures);
  spdlog::warn("control: reply to pid {} not written; disconnected", client->peer.pid);
  return false;
}

}  // namespace radcal::daemon
