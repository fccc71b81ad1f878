// ConfigError: one problem of a configuration, placed at its file and line.
//
// The loader reports every problem of a file at once rather than stopping at the first, so that
// a technician fixes a configuration in one round instead of one error per daemon restart. Each
// problem names the file, the line (1-based, as editors count) and the full key path of the value
// at fault, e.g. "radcald.yaml:14: radars[1].serial.device: required when source is serial".
#pragma once

#include <string>
#include <vector>

namespace radcal::daemon {

struct ConfigError {
  /// The file name as given to the loader; empty for a DaemonConfig checked in memory.
  std::string file;
  /// 1-based; 0 when the problem has no place in a file (a value set in memory, a missing file).
  int line = 0;
  /// "window.length_s", "radars[2].name"; empty for problems of the file as a whole.
  std::string key;
  std::string message;

  /// "FILE:LINE: key.path: message", leaving out what is empty or 0.
  std::string ToString() const;

  bool operator==(const ConfigError&) const = default;
};

/// Every error's ToString(), one per line.
std::string ToString(const std::vector<ConfigError>& errors);

}  // namespace radcal::daemon
