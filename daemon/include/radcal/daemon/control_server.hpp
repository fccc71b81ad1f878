// ControlServer: radcald's control socket, a Unix stream socket on a thread of its own.
//
// The protocol is one JSON object per line in each direction: a client connects, writes a request
// line, reads the reply line, and may go on with more requests on the same connection. What the
// requests mean is the handler's business (control_handler.hpp); this class only moves lines.
//
// Who may talk. The socket is created with mode 0660, so that the file system already keeps out
// everyone but the daemon's user and the socket's group (the runtime directory's group, or the
// daemon's). Every connection's peer is checked again with SO_PEERCRED (and SO_PEERGROUPS for its
// supplementary groups), so that a socket made world-writable by mistake still refuses strangers:
// allowed are root, the daemon's own uid and members of the socket's group. A refused peer gets
// one error line, is disconnected, counted and logged.
//
// Bad clients never stop the daemon. A line that is no JSON object, or a request longer than
// max_request_bytes without a newline, gets an error reply and the connection is closed; a client
// that stays idle longer than idle_timeout is dropped; beyond max_clients connections a new one is
// told so and closed. Each of these is counted.
//
// Threads. One thread serves every connection with ppoll: a request is handled as soon as its line
// is complete, in the order lines complete, so several clients may be connected at once and their
// requests interleave. The handler runs on the server thread; a handler that waits (a command for
// the estimator thread) holds the others up for that long, which is why its waits are short.
// Stop() wakes the thread through a StopSignal, whatever it is blocked in, and joins it.
#pragma once

#include <sys/types.h>

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>
#include <vector>

#include "radcal/core/result.hpp"
#include "radcal/core/time.hpp"
#include "radcal/platform/stop_signal.hpp"

namespace radcal::daemon {

/// The peer of a connection, as the kernel reports it.
struct PeerIdentity {
  pid_t pid = 0;
  uid_t uid = 0;
  gid_t gid = 0;
  /// Supplementary groups (SO_PEERGROUPS); empty when the kernel cannot tell.
  std::vector<gid_t> groups;
};

/// Root, the daemon's own uid, and members of the socket's group (primary or supplementary).
bool IsPeerAllowed(const PeerIdentity& peer, uid_t daemon_uid, gid_t socket_gid);

struct ControlServerOptions {
  /// <runtime_dir>/control.sock; the folder is created when missing.
  std::filesystem::path socket_path;
  /// Longest request line, newline excluded.
  std::size_t max_request_bytes = 64 * 1024;
  std::size_t max_clients = 8;
  /// A connection without a complete request for this long is closed.
  Duration idle_timeout = std::chrono::seconds(30);
  /// How long a reply may take to be written before the client is dropped.
  Duration write_timeout = std::chrono::seconds(2);
};

struct ControlServerCounters {
  std::uint64_t connections = 0;
  std::uint64_t requests = 0;
  std::uint64_t refused_peers = 0;
  std::uint64_t too_many_clients = 0;
  /// Lines that are no JSON object.
  std::uint64_t bad_requests = 0;
  std::uint64_t oversize_requests = 0;
  std::uint64_t idle_drops = 0;
  /// Replies that could not be written (the client went away or did not read).
  std::uint64_t write_failures = 0;
};

class ControlServer {
 public:
  /// The reply to one request object; it runs on the server thread.
  using Handler = std::function<nlohmann::json(const nlohmann::json& request)>;

  /// Binds the socket (removing a stale one, refusing to take over one that a live server
  /// answers on), sets its mode to 0660 and starts the thread. Errors: kIoError (the folder, the
  /// bind, the thread's stop signal), kInvalidArgument (a path too long for a Unix socket),
  /// kFailedPrecondition (another server is listening there).
  static Result<std::unique_ptr<ControlServer>> Start(ControlServerOptions options,
                                                      Handler handler);

  ControlServer(const ControlServer&) = delete;
  ControlServer& operator=(const ControlServer&) = delete;
  /// Stops and removes the socket.
  ~ControlServer();

  /// Ends the thread at once and closes every connection (any thread; idempotent).
  void Stop();

  const std::filesystem::path& socket_path() const { return options_.socket_path; }
  /// The group whose members may connect (the socket file's group).
  gid_t socket_gid() const { return socket_gid_; }
  ControlServerCounters counters() const;

 private:
  struct Client;

  ControlServer(ControlServerOptions options, Handler handler, int listen_fd, gid_t socket_gid,
                platform::StopSignal stop);
  void Serve();
  void Accept();
  /// Drops the clients that have closed their end with nothing left to read (one-shot clients
  /// whose hang-up the poll loop has not seen yet), so that they do not count against the limit.
  void DropClosedClients();
  /// False when the client is to be closed.
  bool ReadFrom(Client* client);
  /// Tells the client its request is too long; false (the client is to be closed).
  bool RefuseOversize(Client* client);
  bool Reply(Client* client, const nlohmann::json& reply);
  void Count(std::uint64_t ControlServerCounters::*counter);

  ControlServerOptions options_;
  Handler handler_;
  int listen_fd_ = -1;
  gid_t socket_gid_ = 0;
  uid_t daemon_uid_ = 0;
  platform::StopSignal stop_;
  std::vector<std::unique_ptr<Client>> clients_;
  mutable std::mutex counters_mutex_;
  ControlServerCounters counters_;
  std::mutex join_mutex_;
  std::thread thread_;
};

}  // namespace radcal::daemon
