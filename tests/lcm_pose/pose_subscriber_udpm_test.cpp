// A real UDP multicast round trip: a publisher process and a subscriber process exchange poses
// over LCM's udpm provider inside a network namespace that the test creates, so the traffic never
// leaves it. The namespace gets what TEST-ENVIRONMENT prescribes for LCM: lo up and a route for
// 239.0.0.0/8 on lo.
//
//   test process ── fork ──> subscriber (unshare(CLONE_NEWNET), lo up, route) ── fork ──> publisher
//        ^                        |  subscribes, then tells the publisher to go
//        └── report pipe ─────────┘  "OK", "SKIP: why" or "FAIL: what"
//
// Both children are single-threaded when they fork, arm an alarm so that nothing can hang, and
// leave through _exit so that no test-framework state of the parent runs twice.
#include <arpa/inet.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <net/if.h>
#include <net/route.h>
#include <netinet/in.h>
#include <sched.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <string>
#include <system_error>
#include <thread>

#include "radcal/lcm_pose/pose_publisher.hpp"
#include "radcal/lcm_pose/pose_subscriber.hpp"

namespace radcal::lcm_pose {
namespace {

using namespace std::chrono_literals;

constexpr char kUrl[] = "udpm://239.255.76.67:7667?ttl=0";
constexpr char kChannel[] = "NETNS_CAMERA_POSE";
constexpr int kPoseCount = 50;
constexpr unsigned kAlarmSeconds = 30;

std::string ErrnoText(const char* what) {
  return std::string(what) + ": " + std::generic_category().message(errno);
}

/// lo up and 239.0.0.0/8 routed to it, as `ip link set lo up; ip route add 239.0.0.0/8 dev lo`.
std::string ConfigureLoopback() {
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return ErrnoText("socket");
  ifreq interface_request{};
  std::strncpy(interface_request.ifr_name, "lo", IFNAMSIZ - 1);
  if (::ioctl(fd, SIOCGIFFLAGS, &interface_request) != 0) return ErrnoText("SIOCGIFFLAGS lo");
  interface_request.ifr_flags = static_cast<short>(interface_request.ifr_flags | IFF_UP);
  if (::ioctl(fd, SIOCSIFFLAGS, &interface_request) != 0) return ErrnoText("SIOCSIFFLAGS lo up");
  rtentry route{};
  auto* destination = reinterpret_cast<sockaddr_in*>(&route.rt_dst);
  destination->sin_family = AF_INET;
  destination->sin_addr.s_addr = htonl(0xEF000000u);  // 239.0.0.0
  auto* mask = reinterpret_cast<sockaddr_in*>(&route.rt_genmask);
  mask->sin_family = AF_INET;
  mask->sin_addr.s_addr = htonl(0xFF000000u);  // /8
  route.rt_flags = RTF_UP;
  char device[] = "lo";
  route.rt_dev = device;
  if (::ioctl(fd, SIOCADDRT, &route) != 0) return ErrnoText("SIOCADDRT 239.0.0.0/8 dev lo");
  ::close(fd);
  return "";
}

PoseMessage NthPose(int i) {
  StampedPose pose;
  pose.stamp = Timestamp(1'700'000'000'000'000'000 + 10'000'000LL * i);  // 100 Hz, Unix epoch ns
  pose.q_world_body = Eigen::Quaterniond(Eigen::AngleAxisd(0.02 * i, Eigen::Vector3d::UnitY()));
  pose.p_world_body = Eigen::Vector3d(0.05 * i, 0.0, 1.5);
  if (i % 5 == 0) {
    pose.covariance = Eigen::Matrix<double, 6, 6>::Identity() * (1e-6 * (i + 1));
  }
  pose.segment = i < kPoseCount / 2 ? 0u : 1u;
  return MakePoseMessage(pose, "map", "camera", true);
}

[[noreturn]] void RunPublisher(int go_fd) {
  ::alarm(kAlarmSeconds);
  char go = 0;
  // EOF (the subscriber died before subscribing) ends the publisher as well.
  if (::read(go_fd, &go, 1) != 1) ::_exit(3);
  Result<std::shared_ptr<LcmBus>> bus = LcmBus::Open(kUrl);
  if (!bus.ok()) ::_exit(4);
  for (int i = 0; i < kPoseCount; ++i) {
    if (!PublishPose(**bus, kChannel, NthPose(i)).ok()) ::_exit(5);
    std::this_thread::sleep_for(2ms);  // a paced source, far from the socket buffer's limits
  }
  bus->reset();
  ::_exit(0);
}

/// The subscriber side; returns the report line.
std::string RunSubscriber() {
  if (::unshare(CLONE_NEWNET) != 0) return "SKIP: " + ErrnoText("unshare(CLONE_NEWNET)");
  if (const std::string error = ConfigureLoopback(); !error.empty()) {
    return "SKIP: cannot configure the namespace's loopback: " + error;
  }
  int go[2];
  if (::pipe2(go, O_CLOEXEC) != 0) return "FAIL: " + ErrnoText("pipe2");
  const pid_t publisher = ::fork();
  if (publisher < 0) return "FAIL: " + ErrnoText("fork");
  if (publisher == 0) {
    ::close(go[1]);
    RunPublisher(go[0]);
  }
  ::close(go[0]);

  std::string report = "OK";
  {
    Result<std::shared_ptr<LcmBus>> bus = LcmBus::Open(kUrl);
    if (!bus.ok()) {
      report = "FAIL: " + bus.error().ToString();
    } else {
      PoseSubscriberOptions options;
      options.channel = kChannel;
      options.validation.expected_world_frame = "map";
      options.validation.expected_body_frame = "camera";
      Result<std::unique_ptr<PoseSubscriber>> subscriber = PoseSubscriber::Start(*bus, options);
      if (!subscriber.ok()) {
        report = "FAIL: " + subscriber.error().ToString();
      } else {
        const char signal = 'g';
        if (::write(go[1], &signal, 1) != 1) report = "FAIL: " + ErrnoText("write go");
        for (int i = 0; i < kPoseCount && report == "OK"; ++i) {
          ReceivedPose received;
          const NextResult result = (*subscriber)->Next(3s, &received);
          if (result != NextResult::kPose) {
            report = "FAIL: pose " + std::to_string(i) + ": " + ToString(result);
            break;
          }
          const PoseMessage expected = NthPose(i);
          const StampedPose& pose = received.pose;
          const Eigen::Vector4d q(pose.q_world_body.w(), pose.q_world_body.x(),
                                  pose.q_world_body.y(), pose.q_world_body.z());
          const bool same = pose.stamp.ns() == expected.stamp_ns &&
                            pose.p_world_body == expected.p_world_body &&
                            (q - expected.q_world_body_wxyz).cwiseAbs().maxCoeff() < 1e-15 &&
                            pose.segment == expected.segment &&
                            pose.covariance.has_value() == expected.covariance.has_value() &&
                            (!pose.covariance || *pose.covariance == *expected.covariance);
          if (!same) report = "FAIL: pose " + std::to_string(i) + " differs from what was sent";
        }
        const PoseSubscriberStats stats = (*subscriber)->stats();
        if (report == "OK" && (stats.accepted != kPoseCount || stats.rejected_total() != 0)) {
          report = "FAIL: accepted " + std::to_string(stats.accepted) + ", rejected " +
                   std::to_string(stats.rejected_total());
        }
      }
    }
  }
  ::close(go[1]);
  int status = 0;
  if (::waitpid(publisher, &status, 0) != publisher) return "FAIL: " + ErrnoText("waitpid");
  if (report == "OK" && !(WIFEXITED(status) && WEXITSTATUS(status) == 0)) {
    report = "FAIL: publisher ended with status " + std::to_string(status);
  }
  return report;
}

TEST(PoseSubscriberUdpm, RoundTripBetweenProcessesInANetworkNamespace) {
  int report_pipe[2];
  ASSERT_EQ(::pipe2(report_pipe, O_CLOEXEC), 0) << ErrnoText("pipe2");
  const pid_t child = ::fork();
  ASSERT_GE(child, 0) << ErrnoText("fork");
  if (child == 0) {
    ::alarm(kAlarmSeconds);
    ::close(report_pipe[0]);
    const std::string report = RunSubscriber();
    const ssize_t written = ::write(report_pipe[1], report.data(), report.size());
    ::_exit(written == static_cast<ssize_t>(report.size()) ? 0 : 1);
  }
  ::close(report_pipe[1]);
  std::string report;
  char buffer[512];
  for (;;) {
    const ssize_t n = ::read(report_pipe[0], buffer, sizeof(buffer));
    if (n > 0) {
      report.append(buffer, static_cast<std::size_t>(n));
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    break;  // EOF: the child is done (or was ended by its alarm)
  }
  ::close(report_pipe[0]);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0)
      << "subscriber process status " << status << ", report '" << report << "'";
  if (report.rfind("SKIP: ", 0) == 0) GTEST_SKIP() << report.substr(6);
  EXPECT_EQ(report, "OK");
}

}  // namespace
}  // namespace radcal::lcm_pose
