// What radcald's end-to-end tests share: running the real radcal and radcald executables,
// simulated recordings, the state directory read as a user reads it (nlohmann json), and a
// calibration's errors against the simulator's truth.
#pragma once

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "radcal/calib/calibration_json.hpp"
#include "radcal/geometry/so3.hpp"

namespace radcal::testing {

/// The targets of `radcal calibrate` (README): every answer the daemon commits must meet them.
inline constexpr double kRotationTargetDeg = 0.3;
inline constexpr double kTranslationTargetM = 0.02;
inline constexpr double kTimeOffsetTargetS = 0.002;
inline constexpr double kScaleTargetRelative = 0.005;

inline std::string ReadText(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

inline nlohmann::json ReadJson(const std::filesystem::path& path) {
  return nlohmann::json::parse(ReadText(path));
}

/// history.jsonl, one object per line (every line must be JSON: the tests never tear a write).
inline std::vector<nlohmann::json> ReadHistory(const std::filesystem::path& path) {
  std::vector<nlohmann::json> entries;
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) {
    if (!line.empty()) entries.push_back(nlohmann::json::parse(line));
  }
  return entries;
}

inline std::vector<nlohmann::json> EventsNamed(const std::vector<nlohmann::json>& history,
                                               const std::string& event) {
  std::vector<nlohmann::json> found;
  for (const nlohmann::json& entry : history) {
    if (entry.at("event") == event) found.push_back(entry);
  }
  return found;
}

/// A child process running one of the project's executables, its stdout and stderr in one file.
class ChildProcess {
 public:
  /// Starts argv[0] with argv; `environment` entries ("NAME=value") are added to this process's.
  /// `watchdog_pid_for_child`: set WATCHDOG_PID to the child's own pid (what systemd does).
  static ChildProcess Start(const std::vector<std::string>& argv,
                            const std::filesystem::path& output,
                            const std::vector<std::string>& environment = {},
                            bool watchdog_pid_for_child = false) {
    const pid_t pid = ::fork();
    if (pid == 0) {
      const int fd = ::open(output.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (fd < 0) ::_exit(127);
      ::dup2(fd, STDOUT_FILENO);
      ::dup2(fd, STDERR_FILENO);
      for (const std::string& entry : environment) ::putenv(const_cast<char*>(entry.c_str()));
      std::string watchdog_pid = "WATCHDOG_PID=" + std::to_string(::getpid());
      if (watchdog_pid_for_child) ::putenv(watchdog_pid.data());
      std::vector<char*> args;
      for (const std::string& arg : argv) args.push_back(const_cast<char*>(arg.c_str()));
      args.push_back(nullptr);
      ::execv(args[0], args.data());
      ::_exit(127);
    }
    return ChildProcess(pid, output);
  }

  ChildProcess(ChildProcess&& other) noexcept
      : pid_(std::exchange(other.pid_, -1)), output_(std::move(other.output_)) {}
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;
  ~ChildProcess() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }

  pid_t pid() const { return pid_; }
  void Signal(int signal) const { ::kill(pid_, signal); }

  /// The exit code, or nullopt when the child has not exited within `timeout` (or died of a
  /// signal, reported as 128 + signal).
  std::optional<int> WaitFor(std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (true) {
      int status = 0;
      const pid_t done = ::waitpid(pid_, &status, WNOHANG);
      if (done == pid_) {
        pid_ = -1;
        return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      }
      if (std::chrono::steady_clock::now() >= deadline) return std::nullopt;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }

  int Wait() {
    int status = 0;
    ::waitpid(pid_, &status, 0);
    pid_ = -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  }

  std::string Output() const { return ReadText(output_); }

 private:
  ChildProcess(pid_t pid, std::filesystem::path output) : pid_(pid), output_(std::move(output)) {}

  pid_t pid_;
  std::filesystem::path output_;
};

struct RunResult {
  int exit_code = -1;
  std::string output;  // stdout and stderr
};

/// Runs argv[0] to its end.
inline RunResult RunToEnd(const std::vector<std::string>& argv,
                          const std::filesystem::path& output) {
  ChildProcess child = ChildProcess::Start(argv, output);
  RunResult result;
  result.exit_code = child.Wait();
  result.output = child.Output();
  return result;
}

/// `radcal simulate <args> --out dir`; the folder's files (radar_canfd.log, camera_tum.txt,
/// truth.json, ...) are its recording.
inline RunResult Simulate(std::vector<std::string> args, const std::filesystem::path& dir) {
  std::vector<std::string> argv = {RADCAL_PATH, "simulate"};
  argv.insert(argv.end(), args.begin(), args.end());
  argv.push_back("--out");
  argv.push_back(dir.string());
  return RunToEnd(argv, dir.string() + ".simulate.log");
}

/// `radcald --replay-radar dir/radar_canfd.log --replay-camera-poses dir/camera_tum.txt
/// --state-dir state --quiet <extra>`.
inline RunResult Replay(const std::filesystem::path& radar, const std::filesystem::path& camera,
                        const std::filesystem::path& state_dir,
                        const std::vector<std::string>& extra = {}) {
  std::vector<std::string> argv = {
      RADCALD_PATH,    "--replay-radar", radar.string(),     "--replay-camera-poses",
      camera.string(), "--state-dir",    state_dir.string(), "--quiet"};
  argv.insert(argv.end(), extra.begin(), extra.end());
  return RunToEnd(argv, state_dir.string() + ".radcald.log");
}

/// The simulator's mounting (or the knocked one), time offset and scale.
struct Truth {
  geometry::SE3<double> T_cr;
  double time_offset_s = 0.0;
  double scale = 1.0;
};

inline Truth TruthOf(const nlohmann::json& truth, bool after_knock = false) {
  Truth t;
  const nlohmann::json& extrinsic =
      after_knock ? truth.at("knock").at("T_cam_radar_after") : truth.at("T_cam_radar");
  Result<geometry::SE3<double>> T = calib::ExtrinsicFromJson(extrinsic, "truth.json");
  EXPECT_TRUE(T.ok()) << T.error().ToString();
  if (T.ok()) t.T_cr = *T;
  t.time_offset_s = truth.at("time_offset_s").get<double>();
  t.scale = truth.at("scale").get<double>();
  return t;
}

/// A calibration's errors against the truth, in the units of the targets.
struct CalibrationError {
  /// The rotation error as a rotation vector in the camera frame, log(R_est R_true^T) [deg].
  Eigen::Vector3d rotation_deg = Eigen::Vector3d::Zero();
  /// t_est - t_true [m].
  Eigen::Vector3d translation_m = Eigen::Vector3d::Zero();
  double time_offset_s = 0.0;
  /// s_est / s_true - 1.
  double scale_relative = 0.0;

  bool WithinTargets() const {
    return rotation_deg.norm() <= kRotationTargetDeg &&
           translation_m.norm() <= kTranslationTargetM &&
           std::abs(time_offset_s) <= kTimeOffsetTargetS &&
           std::abs(scale_relative) <= kScaleTargetRelative;
  }
  std::string Describe() const {
    std::ostringstream out;
    out << "rotation " << rotation_deg.norm() << " deg, translation " << translation_m.norm() * 100
        << " cm, time offset " << time_offset_s * 1e3 << " ms, scale " << scale_relative * 100
        << " %";
    return out.str();
  }
};

/// `calibration` is a result.json object (T_cam_radar, time_offset_s, scale).
inline CalibrationError ErrorOf(const nlohmann::json& calibration, const Truth& truth) {
  CalibrationError error;
  Result<geometry::SE3<double>> T =
      calib::ExtrinsicFromJson(calibration.at("T_cam_radar"), "calibration");
  EXPECT_TRUE(T.ok()) << T.error().ToString();
  if (!T.ok()) return error;
  error.rotation_deg =
      geometry::LogSO3(Eigen::Matrix3d(T->R * truth.T_cr.R.transpose())) * 180.0 / std::numbers::pi;
  error.translation_m = T->t - truth.T_cr.t;
  error.time_offset_s = calibration.at("time_offset_s").get<double>() - truth.time_offset_s;
  error.scale_relative = calibration.at("scale").get<double>() / truth.scale - 1.0;
  return error;
}

/// The first stamp of a TUM file [s]: the start of the recording's data.
inline double FirstTumStamp(const std::filesystem::path& tum) {
  std::ifstream in(tum);
  for (std::string line; std::getline(in, line);) {
    if (!line.empty() && line[0] != '#') return std::stod(line);
  }
  return 0.0;
}

}  // namespace radcal::testing
