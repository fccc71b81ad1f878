// radcald's Daemon run in the test's own process on recordings, so that a test reads what the
// control socket would show (its status: excitation report, counters) after the replay.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <utility>

#include "radcal/daemon/daemon.hpp"

namespace radcal::testing {

/// Replays `radar` and `camera` with `config` into `state_dir`; the daemon after the end of the
/// inputs, null when it could not be created (the failure is recorded).
inline std::unique_ptr<daemon::Daemon> ReplayInProcess(daemon::DaemonConfig config,
                                                       const std::filesystem::path& radar,
                                                       const std::filesystem::path& camera,
                                                       const std::filesystem::path& state_dir) {
  config.daemon.state_dir = state_dir.string();
  daemon::ReplayInputs inputs;
  inputs.radar_files = {radar};
  inputs.camera_poses = camera;
  Result<std::unique_ptr<daemon::Daemon>> created =
      daemon::Daemon::Create(std::move(config), std::move(inputs));
  EXPECT_TRUE(created.ok()) << created.error().ToString();
  if (!created.ok()) return nullptr;
  const Status ran = (*created)->Run();
  EXPECT_TRUE(ran.ok()) << ran.error().ToString();
  return std::move(*created);
}

/// The camera source's count of skipped lines (the TUM reader's refusals).
inline std::uint64_t CameraBadLines(const daemon::Daemon& daemon) {
  const daemon::EstimatorStatus status = daemon.CurrentStatus();
  const auto found = status.camera.errors.find("bad_lines");
  return found == status.camera.errors.end() ? 0 : found->second;
}

}  // namespace radcal::testing
