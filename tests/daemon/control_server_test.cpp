// ControlServer over real Unix sockets in a temporary folder: round trips, several clients,
// garbage and oversize requests, the credential check, Stop() while blocked.
#include "radcal/daemon/control_server.hpp"

#include <grp.h>
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "control_client.hpp"
#include "temp_folder.hpp"

namespace radcal::daemon {
namespace {

using nlohmann::json;

// Echoes the request back with a count of the requests seen so far.
struct EchoHandler {
  std::atomic<int> calls{0};
  json operator()(const json& request) {
    const int call = ++calls;
    return json{{"ok", true}, {"echo", request}, {"call", call}};
  }
};

std::unique_ptr<ControlServer> StartServer(const std::filesystem::path& socket, EchoHandler* echo,
                                           ControlServerOptions options = {}) {
  options.socket_path = socket;
  Result<std::unique_ptr<ControlServer>> server =
      ControlServer::Start(options, [echo](const json& request) { return (*echo)(request); });
  EXPECT_TRUE(server.ok()) << server.error().ToString();
  return server.ok() ? std::move(*server) : nullptr;
}

sockaddr_un AddressOf(const std::filesystem::path& socket) {
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  std::strncpy(address.sun_path, socket.c_str(), sizeof(address.sun_path) - 1);
  return address;
}

// A raw client connection, for what the well-behaved client library never sends.
class RawClient {
 public:
  explicit RawClient(const std::filesystem::path& socket) {
    fd_ = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    const sockaddr_un address = AddressOf(socket);
    connected_ = ::connect(fd_, reinterpret_cast<const sockaddr*>(&address), sizeof(address)) == 0;
  }
  ~RawClient() { ::close(fd_); }
  bool connected() const { return connected_; }

  // Sends everything; false when the server closed before taking it all.
  bool Send(const std::string& data) {
    std::size_t sent = 0;
    while (sent < data.size()) {
      const ssize_t n = ::send(fd_, data.data() + sent, data.size() - sent, MSG_NOSIGNAL);
      if (n <= 0) return false;
      sent += static_cast<std::size_t>(n);
    }
    return true;
  }
  // One line (without its newline); empty when the server closed first.
  std::string ReadLine() {
    std::string line;
    char c;
    while (::recv(fd_, &c, 1, 0) == 1) {
      if (c == '\n') return line;
      line += c;
    }
    return "";
  }
  // True when the server has closed the connection: end of file, or a reset when it closed
  // with bytes of ours unread.
  bool ClosedByServer() {
    char c;
    const ssize_t n = ::recv(fd_, &c, 1, 0);
    return n == 0 || (n < 0 && errno == ECONNRESET);
  }

 private:
  int fd_ = -1;
  bool connected_ = false;
};

// A server with the echo handler in a fresh folder.
class ControlServerTest : public ::testing::Test {
 protected:
  std::unique_ptr<ControlServer> Start(ControlServerOptions options = {}) {
    return StartServer(socket_, &echo_, options);
  }

  testing::TempFolder folder_;
  EchoHandler echo_;
  std::filesystem::path socket_ = folder_.path() / "control.sock";
};

TEST(ControlServer, AnswersOneRequestPerLineWithTheHandlersReply) {
  testing::TempFolder folder;
  EchoHandler echo;
  const auto socket = folder.path() / "run" / "control.sock";  // the folder is created
  auto server = StartServer(socket, &echo);
  ASSERT_NE(server, nullptr);

  struct stat info {};
  ASSERT_EQ(::stat(socket.c_str(), &info), 0);
  EXPECT_TRUE(S_ISSOCK(info.st_mode));
  EXPECT_EQ(info.st_mode & 0777, 0660u);
  EXPECT_EQ(server->socket_gid(), info.st_gid);

  Result<json> reply = control::Request(socket, json{{"command", "status"}});
  ASSERT_TRUE(reply.ok()) << reply.error().ToString();
  EXPECT_EQ((*reply)["ok"], true);
  EXPECT_EQ((*reply)["echo"]["command"], "status");

  // Several requests on one connection, answered in order.
  RawClient client(socket);
  ASSERT_TRUE(client.connected());
  ASSERT_TRUE(client.Send("{\"command\":\"a\"}\n{\"command\":\"b\"}\n"));
  EXPECT_EQ(json::parse(client.ReadLine())["echo"]["command"], "a");
  EXPECT_EQ(json::parse(client.ReadLine())["echo"]["command"], "b");
  EXPECT_EQ(server->counters().requests, 3u);
  EXPECT_EQ(server->counters().connections, 2u);
}

TEST_F(ControlServerTest, ServesClientsThatAreConnectedAtTheSameTime) {
  auto server = Start();
  ASSERT_NE(server, nullptr);

  // The first client sends half a request and waits: the second is served meanwhile.
  RawClient slow(socket_);
  RawClient fast(socket_);
  ASSERT_TRUE(slow.connected() && fast.connected());
  ASSERT_TRUE(slow.Send("{\"command\":"));
  ASSERT_TRUE(fast.Send("{\"command\":\"fast\"}\n"));
  EXPECT_EQ(json::parse(fast.ReadLine())["echo"]["command"], "fast");
  ASSERT_TRUE(slow.Send("\"slow\"}\n"));
  EXPECT_EQ(json::parse(slow.ReadLine())["echo"]["command"], "slow");

  // Many clients from several threads, one after another on each.
  std::vector<std::thread> threads;
  std::atomic<int> good{0};
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      for (int i = 0; i < 10; ++i) {
        Result<json> reply = control::Request(socket_, json{{"command", "x"}, {"i", t * 100 + i}});
        if (reply.ok() && (*reply)["echo"]["i"] == t * 100 + i) ++good;
      }
    });
  }
  for (std::thread& thread : threads) thread.join();
  EXPECT_EQ(good, 40);
}

TEST_F(ControlServerTest, AnswersGarbageWithAnErrorDropsTheClientAndGoesOn) {
  auto server = Start();
  ASSERT_NE(server, nullptr);

  for (const std::string& garbage :
       std::vector<std::string>{"this is no json\n", "[1, 2, 3]\n", "\x01\xff{\n"}) {
    RawClient client(socket_);
    ASSERT_TRUE(client.Send(garbage));
    const json reply = json::parse(client.ReadLine());
    EXPECT_EQ(reply["ok"], false);
    EXPECT_NE(reply["error"].get<std::string>().find("JSON object"), std::string::npos);
    EXPECT_TRUE(client.ClosedByServer());
  }
  EXPECT_EQ(server->counters().bad_requests, 3u);
  EXPECT_EQ(echo_.calls, 0);
  Result<json> reply = control::Request(socket_, json{{"command", "status"}});
  ASSERT_TRUE(reply.ok()) << reply.error().ToString();
  EXPECT_EQ((*reply)["ok"], true);
}

TEST_F(ControlServerTest, AnswersAnOversizeRequestWithAnErrorDropsTheClientAndGoesOn) {
  auto server = Start();
  ASSERT_NE(server, nullptr);

  {
    // 1 MB without a newline: the server stops reading at its limit, answers and closes, so the
    // sender may see its send cut off.
    RawClient client(socket_);
    client.Send(std::string(1 << 20, 'x'));
    const json reply = json::parse(client.ReadLine());
    EXPECT_EQ(reply["ok"], false);
    EXPECT_NE(reply["error"].get<std::string>().find("longer than 65536 bytes"), std::string::npos);
  }
  {
    // A complete line that is too long is refused the same way.
    RawClient client(socket_);
    client.Send("{\"pad\":\"" + std::string(70000, 'y') + "\"}\n");
    EXPECT_EQ(json::parse(client.ReadLine())["ok"], false);
  }
  EXPECT_EQ(server->counters().oversize_requests, 2u);
  EXPECT_EQ(echo_.calls, 0);
  Result<json> reply = control::Request(socket_, json{{"command", "status"}});
  ASSERT_TRUE(reply.ok()) << reply.error().ToString();
  EXPECT_EQ((*reply)["call"], 1);
}

TEST(ControlServer, StopEndsAServerBlockedInAcceptAndOneWithAnIdleClient) {
  testing::TempFolder folder;
  EchoHandler echo;
  const auto socket = folder.path() / "control.sock";
  {
    auto server = StartServer(socket, &echo);
    ASSERT_NE(server, nullptr);
    server->Stop();  // no client ever: the thread waits in ppoll on the listening socket
    server->Stop();  // idempotent
  }
  EXPECT_FALSE(std::filesystem::exists(socket)) << "the socket is removed with the server";
  auto server = StartServer(socket, &echo);
  ASSERT_NE(server, nullptr);
  RawClient idle(socket);
  // One answered request first: the connection is accepted, not waiting in the backlog.
  ASSERT_TRUE(idle.Send("{\"command\":\"x\"}\n"));
  ASSERT_FALSE(idle.ReadLine().empty());
  ASSERT_TRUE(idle.Send("{\"half\":"));
  server->Stop();
  EXPECT_TRUE(idle.ClosedByServer());
}

TEST(ControlServer, ReplacesAStaleSocketButNotALiveOne) {
  testing::TempFolder folder;
  EchoHandler echo;
  const auto socket = folder.path() / "control.sock";
  {
    // A socket file nobody listens on, as a killed daemon leaves it.
    const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
    const sockaddr_un address = AddressOf(socket);
    ASSERT_EQ(::bind(fd, reinterpret_cast<const sockaddr*>(&address), sizeof(address)), 0);
    ::close(fd);
  }
  auto server = StartServer(socket, &echo);
  ASSERT_NE(server, nullptr);
  ControlServerOptions options;
  options.socket_path = socket;
  Result<std::unique_ptr<ControlServer>> second = ControlServer::Start(options, [](const json&) {
    return json{{"ok", true}};
  });
  ASSERT_FALSE(second.ok());
  EXPECT_EQ(second.error().code, ErrorCode::kFailedPrecondition);
  EXPECT_TRUE(control::Request(socket, json{{"command", "status"}}).ok());
}

TEST(ControlServer, RefusesClientsBeyondItsLimit) {
  testing::TempFolder folder;
  EchoHandler echo;
  ControlServerOptions options;
  options.max_clients = 2;
  const auto socket = folder.path() / "control.sock";
  auto server = StartServer(socket, &echo, options);
  ASSERT_NE(server, nullptr);
  RawClient first(socket);
  RawClient second(socket);
  ASSERT_TRUE(first.Send("{\"command\":\"1\"}\n") && second.Send("{\"command\":\"2\"}\n"));
  ASSERT_FALSE(first.ReadLine().empty());
  ASSERT_FALSE(second.ReadLine().empty());
  RawClient third(socket);
  const json refused = json::parse(third.ReadLine());
  EXPECT_EQ(refused["ok"], false);
  EXPECT_NE(refused["error"].get<std::string>().find("too many clients"), std::string::npos);
  EXPECT_EQ(server->counters().too_many_clients, 1u);
}

TEST(PeerCheck, AllowsRootTheDaemonsUserAndTheSocketsGroupOnly) {
  const uid_t daemon_uid = 1000;
  const gid_t socket_gid = 2000;
  EXPECT_TRUE(IsPeerAllowed({1, 0, 0, {}}, daemon_uid, socket_gid));                // root
  EXPECT_TRUE(IsPeerAllowed({1, 1000, 1000, {}}, daemon_uid, socket_gid));          // the daemon
  EXPECT_TRUE(IsPeerAllowed({1, 1234, 2000, {}}, daemon_uid, socket_gid));          // primary group
  EXPECT_TRUE(IsPeerAllowed({1, 1234, 1234, {27, 2000}}, daemon_uid, socket_gid));  // supplementary
  EXPECT_FALSE(IsPeerAllowed({1, 1234, 1234, {27, 100}}, daemon_uid, socket_gid));
  EXPECT_FALSE(IsPeerAllowed({1, 65534, 65534, {}}, daemon_uid, socket_gid));
}

TEST_F(ControlServerTest, TheServerAllowsItsOwnUser) {
  auto server = Start();
  ASSERT_NE(server, nullptr);
  EXPECT_TRUE(control::Request(socket_, json{{"command", "status"}}).ok());
  EXPECT_EQ(server->counters().refused_peers, 0u);
}

// A stranger (uid and gid nobody) on a socket_ that was made world-writable by mistake: the
// file system lets it connect, the credential check refuses it. Needs root to change uid.
TEST(PeerCheck, TheServerRefusesAStrangerWithAReplyAndCountsIt) {
  if (::geteuid() != 0) GTEST_SKIP() << "needs root to connect as another user";
  testing::TempFolder folder;
  EchoHandler echo;
  const auto socket = folder.path() / "control.sock";
  auto server = StartServer(socket, &echo);
  ASSERT_NE(server, nullptr);
  ASSERT_EQ(::chmod(folder.path().c_str(), 0755), 0);
  ASSERT_EQ(::chmod(socket.c_str(), 0666), 0);
  ASSERT_NE(server->socket_gid(), 65534u);

  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    // Only async-signal-safe calls in the child of a threaded process.
    if (::setgroups(0, nullptr) != 0 || ::setgid(65534) != 0 || ::setuid(65534) != 0) _exit(10);
    const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
    const sockaddr_un address = AddressOf(socket);
    if (::connect(fd, reinterpret_cast<const sockaddr*>(&address), sizeof(address)) != 0) _exit(11);
    const char request[] = "{\"command\":\"status\"}\n";
    (void)!::send(fd, request, sizeof(request) - 1, MSG_NOSIGNAL);
    static char reply[512];
    std::size_t got = 0;
    ssize_t n;
    while (got < sizeof(reply) - 1 &&
           (n = ::recv(fd, reply + got, sizeof(reply) - 1 - got, 0)) > 0) {
      got += static_cast<std::size_t>(n);
    }
    reply[got] = '\0';
    _exit(std::strstr(reply, "permission denied") != nullptr && std::strstr(reply, "\"ok\":false")
              ? 0
              : 12);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << "10: setuid, 11: connect, 12: no refusal reply";
  EXPECT_EQ(server->counters().refused_peers, 1u);
  EXPECT_EQ(echo.calls, 0);
}

}  // namespace
}  // namespace radcal::daemon
