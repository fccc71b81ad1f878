// radcald as systemd runs it: the messages of sd_notify(3) read from a Unix datagram socket this
// test binds (NOTIFY_SOCKET), the stop signals, and a configuration full of mistakes.
//   - SIGTERM / SIGINT while a paced replay solves: exit 0 within 2 s, STOPPING=1, state on disk;
//   - READY=1 once, STATUS= with the state after every tick;
//   - WATCHDOG=1 while the estimator makes progress, none while its input blocks it (the camera
//     poses come through a FIFO the test writes, and stops writing);
//   - an invalid --config: every error at once, exit 1.
#include <gtest/gtest.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>

#include <algorithm>
#include <chrono>
#include <cstring>

#include "replay_support.hpp"
#include "temp_folder.hpp"
#include "whole_files.hpp"

namespace radcal::testing {
namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

// The socket systemd listens on for a Type=notify service, bound by the test.
class NotifySocket {
 public:
  explicit NotifySocket(const std::filesystem::path& path) : path_(path) {
    fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    EXPECT_GE(fd_, 0) << std::strerror(errno);
    sockaddr_un address{};
    address.sun_family = AF_UNIX;
    EXPECT_LT(path.string().size(), sizeof(address.sun_path));
    std::strncpy(address.sun_path, path.c_str(), sizeof(address.sun_path) - 1);
    EXPECT_EQ(::bind(fd_, reinterpret_cast<const sockaddr*>(&address), sizeof(address)), 0)
        << std::strerror(errno);
  }
  NotifySocket(const NotifySocket&) = delete;
  NotifySocket& operator=(const NotifySocket&) = delete;
  ~NotifySocket() { ::close(fd_); }

  std::string Environment() const { return "NOTIFY_SOCKET=" + path_.string(); }

  /// The next message, or nullopt when none comes within `timeout`.
  std::optional<std::string> Receive(milliseconds timeout) {
    pollfd poll_fd{fd_, POLLIN, 0};
    if (::poll(&poll_fd, 1, static_cast<int>(timeout.count())) <= 0) return std::nullopt;
    char buffer[4096];
    const ssize_t n = ::recv(fd_, buffer, sizeof(buffer), 0);
    if (n <= 0) return std::nullopt;
    std::string message(buffer, static_cast<std::size_t>(n));
    messages_.push_back(message);
    return message;
  }

  /// Receives until a message starts with `prefix` and contains `part`, or `timeout` passes.
  std::optional<std::string> WaitFor(const std::string& prefix, const std::string& part,
                                     milliseconds timeout) {
    const auto deadline = Clock::now() + timeout;
    while (Clock::now() < deadline) {
      const auto left = std::chrono::duration_cast<milliseconds>(deadline - Clock::now());
      std::optional<std::string> message = Receive(std::max(left, milliseconds(1)));
      if (message && message->rfind(prefix, 0) == 0 && message->find(part) != std::string::npos) {
        return message;
      }
    }
    return std::nullopt;
  }

  /// Receives everything that comes for `duration`.
  void ReceiveFor(milliseconds duration) {
    const auto deadline = Clock::now() + duration;
    while (Clock::now() < deadline) {
      const auto left = std::chrono::duration_cast<milliseconds>(deadline - Clock::now());
      Receive(std::max(left, milliseconds(1)));
    }
  }

  /// Everything that is queued now.
  void Drain() {
    while (Receive(milliseconds(0))) {
    }
  }

  std::size_t Count(const std::string& message) const {
    return static_cast<std::size_t>(std::count(messages_.begin(), messages_.end(), message));
  }
  std::size_t CountPrefix(const std::string& prefix) const {
    return static_cast<std::size_t>(
        std::count_if(messages_.begin(), messages_.end(),
                      [&](const std::string& m) { return m.rfind(prefix, 0) == 0; }));
  }
  const std::vector<std::string>& messages() const { return messages_; }

 private:
  std::filesystem::path path_;
  int fd_ = -1;
  std::vector<std::string> messages_;
};

// The child's exit code within `timeout`, reading the notify socket meanwhile as systemd does: a
// full socket would block sd_notify, and the daemon with it.
std::optional<int> WaitForExit(ChildProcess& child, NotifySocket& notify, milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  while (true) {
    if (std::optional<int> exit_code = child.WaitFor(milliseconds(0))) return exit_code;
    if (Clock::now() >= deadline) return std::nullopt;
    notify.ReceiveFor(milliseconds(5));
  }
}

std::string Joined(const std::vector<std::string>& messages) {
  std::string text;
  for (const std::string& m : messages) text += m + "\n";
  return text;
}

class RadcaldSignals : public ::testing::TestWithParam<int> {
 protected:
  static void SetUpTestSuite() {
    folder_ = new TempFolder();
    const RunResult simulated =
        Simulate({"--profile", "handheld", "--seed", "7", "--duration", "600"}, Recording());
    ASSERT_EQ(simulated.exit_code, 0) << simulated.output;
  }
  static void TearDownTestSuite() { delete folder_; }

  static std::filesystem::path Recording() { return folder_->path() / "recording"; }

  static inline TempFolder* folder_ = nullptr;
};

TEST_P(RadcaldSignals, StopsWithinTwoSecondsDuringASolveWithItsStateWritten) {
  const int signal = GetParam();
  TempFolder run;
  NotifySocket notify(run.path() / "notify.sock");
  const std::filesystem::path state_dir = run.path() / "state";
  // At 20 x the recorded pace: the first window is solved after 3 s, the second after 6 s.
  ChildProcess radcald = ChildProcess::Start(
      {RADCALD_PATH, "--replay-radar", (Recording() / "radar_canfd.log").string(),
       "--replay-camera-poses", (Recording() / "camera_tum.txt").string(), "--state-dir",
       state_dir.string(), "--speed", "20", "--quiet"},
      run.path() / "radcald.log", {notify.Environment()});

  ASSERT_TRUE(notify.WaitFor("READY=1", "", milliseconds(20000))) << radcald.Output();
  // The tick that hands the second window to the worker, after the first was accepted: the
  // signal comes while that solve runs.
  ASSERT_TRUE(notify.WaitFor("STATUS=radar0: calibrated, 1 of 1 windows accepted", "started",
                             milliseconds(60000)))
      << Joined(notify.messages()) << radcald.Output();
  radcald.Signal(signal);
  const auto signalled = Clock::now();
  const std::optional<int> exit_code = WaitForExit(radcald, notify, milliseconds(2000));
  ASSERT_TRUE(exit_code.has_value()) << "still running 2 s after the signal\n" << radcald.Output();
  EXPECT_LE(Clock::now() - signalled, milliseconds(2000));
  EXPECT_EQ(*exit_code, 0) << radcald.Output();
  notify.Drain();
  EXPECT_EQ(notify.Count("READY=1"), 1u) << Joined(notify.messages());
  EXPECT_EQ(notify.Count("STOPPING=1"), 1u) << Joined(notify.messages());
  EXPECT_EQ(notify.messages().back(), "STOPPING=1") << Joined(notify.messages());

  // The state of the first window is on disk, whole.
  const nlohmann::json active = ReadJson(state_dir / "radar0" / "active.json");
  EXPECT_EQ(active.at("state"), "calibrated");
  const std::string history = ReadWholeFile(state_dir / "radar0" / "history.jsonl");
  ASSERT_FALSE(history.empty());
  EXPECT_EQ(history.back(), '\n');
  const std::vector<nlohmann::json> entries = ReadHistory(state_dir / "radar0" / "history.jsonl");
  EXPECT_EQ(EventsNamed(entries, "calibration_accepted").size(), 1u);
  EXPECT_EQ(EventsNamed(entries, "calibration_adopted").size(), 1u);
}

std::string SignalName(const ::testing::TestParamInfo<int>& param) {
  return param.param == SIGTERM ? "Sigterm" : "Sigint";
}

INSTANTIATE_TEST_SUITE_P(TermAndInt, RadcaldSignals, ::testing::Values(SIGTERM, SIGINT),
                         SignalName);

using RadcaldNotify = RadcaldSignals;

TEST_F(RadcaldNotify, StatusLinesAndWatchdogPingsOnlyWhileTheEstimatorProgresses) {
  TempFolder run;
  NotifySocket notify(run.path() / "notify.sock");
  const std::filesystem::path fifo = run.path() / "camera_tum.fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0) << std::strerror(errno);
  std::vector<std::string> poses;
  {
    std::istringstream in(ReadWholeFile(Recording() / "camera_tum.txt"));
    for (std::string line; std::getline(in, line);) poses.push_back(line + "\n");
  }
  // systemd's watchdog interval: a ping is due every 100 ms while the estimator progresses.
  ChildProcess radcald = ChildProcess::Start(
      {RADCALD_PATH, "--replay-radar", (Recording() / "radar_canfd.log").string(),
       "--replay-camera-poses", fifo.string(), "--state-dir", (run.path() / "state").string(),
       "--quiet"},
      run.path() / "radcald.log", {notify.Environment(), "WATCHDOG_USEC=200000"},
      /*watchdog_pid_for_child=*/true);
  // Opening blocks until radcald opens the FIFO for reading.
  std::FILE* camera = std::fopen(fifo.c_str(), "w");
  ASSERT_NE(camera, nullptr);
  std::size_t written = 0;
  // Feeds `count` poses in pieces of a second of data every 50 ms: the estimator ticks all along.
  const auto feed = [&](std::size_t count) {
    const std::size_t end = std::min(poses.size(), written + count);
    while (written < end) {
      const std::size_t piece = std::min<std::size_t>(30, end - written);
      for (std::size_t i = 0; i < piece; ++i) std::fputs(poses[written + i].c_str(), camera);
      std::fflush(camera);
      written += piece;
      notify.ReceiveFor(milliseconds(50));
    }
  };

  ASSERT_TRUE(notify.WaitFor("READY=1", "", milliseconds(20000))) << radcald.Output();
  feed(30 * 40);  // 40 s of data over 2 s
  const std::size_t pings_while_fed = notify.Count("WATCHDOG=1");
  EXPECT_GE(pings_while_fed, 5u) << Joined(notify.messages());
  EXPECT_GE(notify.CountPrefix("STATUS=radar0: uncalibrated"), 30u) << Joined(notify.messages());

  // No more poses: the estimator waits for the camera and makes no progress. After the ping for
  // the last progress, the watchdog stays silent.
  notify.ReceiveFor(milliseconds(300));
  const std::size_t pings_at_stall = notify.Count("WATCHDOG=1");
  notify.ReceiveFor(milliseconds(1500));
  EXPECT_EQ(notify.Count("WATCHDOG=1"), pings_at_stall) << Joined(notify.messages());
  EXPECT_TRUE(radcald.WaitFor(milliseconds(0)) == std::nullopt) << "radcald ended while blocked";

  // The poses come again: so do the pings, and the first windows are calibrated.
  feed(30 * 100);
  EXPECT_GE(notify.Count("WATCHDOG=1"), pings_at_stall + 5u) << Joined(notify.messages());
  std::fclose(camera);  // the end of the camera's recording: the replay ends
  const std::optional<int> exit_code = WaitForExit(radcald, notify, milliseconds(60000));
  ASSERT_TRUE(exit_code.has_value()) << radcald.Output();
  EXPECT_EQ(*exit_code, 0) << radcald.Output();
  notify.Drain();
  EXPECT_GE(notify.CountPrefix("STATUS=radar0: calibrated"), 1u) << Joined(notify.messages());
  EXPECT_EQ(notify.Count("READY=1"), 1u);
  EXPECT_EQ(notify.Count("STOPPING=1"), 1u) << Joined(notify.messages());
  EXPECT_EQ(notify.messages().back(), "STOPPING=1") << Joined(notify.messages());
}

// SIGHUP: an invalid file is refused whole and the service runs on untouched; a valid, changed
// one replaces the running daemon (RELOADING=1, then READY=1 again), which resumes from the state
// directory; the signal of the parameter then stops the reloaded daemon. A configuration of
// recordings runs as a service at the recorded pace here, so that the reload path is the one a
// live service takes.
TEST_P(RadcaldSignals, HangupReloadsAValidConfigurationAndRefusesAnInvalidOneWhole) {
  TempFolder run;
  NotifySocket notify(run.path() / "notify.sock");
  const std::filesystem::path config = run.path() / "radcald.yaml";
  const auto write_config = [&](const std::string& extra) {
    WriteWholeFile(config, "daemon:\n  state_dir: " + (run.path() / "state").string() + "\n" +
                               extra + "camera:\n  source: tum\n  tum:\n    file: " +
                               (Recording() / "camera_tum.txt").string() +
                               "\nradars:\n  - name: front\n    source: replay\n    replay:\n"
                               "      file: " +
                               (Recording() / "radar_canfd.log").string() +
                               "\n      pace: recorded\n      speed: 5\n");
  };
  write_config("");
  ChildProcess radcald = ChildProcess::Start({RADCALD_PATH, "--config", config.string()},
                                             run.path() / "radcald.log", {notify.Environment()});
  ASSERT_TRUE(notify.WaitFor("READY=1", "", milliseconds(20000))) << radcald.Output();

  // Two mistakes: nothing of the file is taken, the daemon goes on.
  WriteWholeFile(config, "daemon:\n  log_levl: info\nwindow:\n  length_s: sixty\n");
  radcald.Signal(SIGHUP);
  notify.ReceiveFor(milliseconds(1500));
  EXPECT_EQ(notify.Count("RELOADING=1"), 0u) << Joined(notify.messages());
  EXPECT_TRUE(radcald.WaitFor(milliseconds(0)) == std::nullopt) << radcald.Output();
  EXPECT_NE(radcald.Output().find("refused, the running configuration is kept"), std::string::npos)
      << radcald.Output();
  EXPECT_NE(radcald.Output().find("daemon.log_levl"), std::string::npos) << radcald.Output();
  EXPECT_NE(radcald.Output().find("window.length_s"), std::string::npos) << radcald.Output();

  // The same file again, unchanged: nothing to do.
  write_config("");
  radcald.Signal(SIGHUP);
  notify.ReceiveFor(milliseconds(1000));
  EXPECT_EQ(notify.Count("RELOADING=1"), 0u) << Joined(notify.messages());
  EXPECT_NE(radcald.Output().find("is unchanged"), std::string::npos) << radcald.Output();

  // A valid change: the daemon of the new configuration takes over.
  write_config("monitor:\n  period_s: 2\n");
  radcald.Signal(SIGHUP);
  ASSERT_TRUE(notify.WaitFor("RELOADING=1", "", milliseconds(10000))) << radcald.Output();
  ASSERT_TRUE(notify.WaitFor("READY=1", "", milliseconds(20000))) << radcald.Output();
  EXPECT_EQ(notify.Count("READY=1"), 2u) << Joined(notify.messages());
  EXPECT_NE(radcald.Output().find("reload: running the new configuration"), std::string::npos)
      << radcald.Output();

  radcald.Signal(GetParam());
  const std::optional<int> exit_code = WaitForExit(radcald, notify, milliseconds(5000));
  ASSERT_TRUE(exit_code.has_value()) << radcald.Output();
  EXPECT_EQ(*exit_code, 0) << radcald.Output();
  EXPECT_EQ(notify.Count("STOPPING=1"), 1u) << Joined(notify.messages());
}

TEST(RadcaldConfig, AnInvalidConfigurationReportsEveryErrorAndExitsOne) {
  TempFolder run;
  const std::filesystem::path config = run.path() / "bad.yaml";
  WriteWholeFile(config,
                 "daemon:\n"
                 "  log_levl: info\n"  // line 2: unknown key
                 "window:\n"
                 "  length_s: sixty\n"  // line 4: wrong type
                 "monitor:\n"
                 "  period_s: 1000\n"  // line 6: out of range
                 "drift:\n"
                 "  policy: maybe\n");  // line 8: not one of the choices
  const RunResult replayed = RunToEnd(
      {RADCALD_PATH, "--config", config.string(), "--replay-radar", "/nonexistent.log",
       "--replay-camera-poses", "/nonexistent.txt", "--state-dir", (run.path() / "state").string()},
      run.path() / "radcald.log");
  EXPECT_EQ(replayed.exit_code, 1) << replayed.output;
  for (const char* expected : {"bad.yaml:2: daemon.log_levl", "bad.yaml:4: window.length_s",
                               "bad.yaml:6: monitor.period_s", "bad.yaml:8: drift.policy"}) {
    EXPECT_NE(replayed.output.find(expected), std::string::npos) << expected << "\n"
                                                                 << replayed.output;
  }
  EXPECT_FALSE(std::filesystem::exists(run.path() / "state")) << "nothing starts on a bad config";

  const RunResult checked =
      RunToEnd({RADCALD_PATH, "--check-config", config.string()}, run.path() / "check.log");
  EXPECT_EQ(checked.exit_code, 1) << checked.output;
  for (const char* expected : {"bad.yaml:2:", "bad.yaml:4:", "bad.yaml:6:", "bad.yaml:8:"}) {
    EXPECT_NE(checked.output.find(expected), std::string::npos) << expected << "\n"
                                                                << checked.output;
  }
}

}  // namespace
}  // namespace radcal::testing
