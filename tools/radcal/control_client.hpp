// The client side of radcald's control socket: one request, one reply, one JSON object per line
// (the protocol is described in daemon/include/radcal/daemon/control_handler.hpp). Nothing of the
// daemon is linked: the tool talks to it only through the socket.
#pragma once

#include <chrono>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "radcal/core/result.hpp"
#include "radcal/core/time.hpp"

namespace radcal::control {

/// Where radcald listens with the shipped configuration (daemon.runtime_dir /run/radcald).
inline constexpr const char* kDefaultSocketPath = "/run/radcald/control.sock";

/// Connects to `socket_path`, writes `request` as one line and reads the one-line reply, all
/// within `timeout`. Errors: kNotFound (no socket: radcald is not running, or another runtime
/// directory), kIoError (refused by the file system or the daemon's credential check, a reply cut
/// off, the timeout), kParseError (a reply that is no JSON object).
Result<nlohmann::json> Request(const std::filesystem::path& socket_path,
                               const nlohmann::json& request,
                               Duration timeout = std::chrono::seconds(10));

}  // namespace radcal::control
