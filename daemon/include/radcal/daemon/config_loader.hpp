// Loading and checking radcald's YAML configuration.
//
// The file is read with yaml-cpp and walked against the schema (config_schema.hpp). Every key
// absent from the file keeps its default, so an empty file (or no file at all: a
// default-constructed DaemonConfig) is a complete configuration. Every problem is collected, none
// stops the walk, and each is reported as "FILE:LINE: key.path: message":
//   - YAML syntax errors (the walk cannot start then);
//   - unknown keys, with "did you mean ..." for a close name or for the same name in another
//     section, and keys given twice in one map;
//   - wrong types (a list where a number belongs, "yes" for a bool, 1.5 for an int);
//   - values out of their range, names that are not one of an enum's choices;
//   - keys every radar section must give (name, source) that one leaves out;
//   - conflicts between values: duplicate radar names, a serial radar without a device, two
//     radars with the same sensor offset on one CAN bus, visual odometry declared metric, ...
// Problems are sorted by line.
//
// Recorded inputs (a replayed radar log, a TUM file, an EuRoC folder, a video file) may stay
// empty in a file: the daemon's command line supplies them. ValidateDaemonConfig with
// require_recorded_inputs checks a configuration after those overrides.
#pragma once

#include <filesystem>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include "radcal/core/result.hpp"
#include "radcal/daemon/config_error.hpp"
#include "radcal/daemon/daemon_config.hpp"

namespace radcal::daemon {

/// A configuration read with all its problems. When `errors` is not empty, `config` holds the
/// values that were valid and defaults elsewhere: for diagnostics only.
struct ConfigLoad {
  DaemonConfig config;
  std::vector<ConfigError> errors;

  bool ok() const { return errors.empty(); }
};

/// Reads and checks the file at `path`. A file that cannot be read is one error at line 0.
ConfigLoad ReadDaemonConfig(const std::filesystem::path& path);

/// Reads and checks YAML `text`; `name` is the file name the errors carry.
ConfigLoad ReadDaemonConfigFromString(std::string_view text, std::string_view name);

/// The configuration of `path`, or one Error with every problem, one per line. Errors: kNotFound
/// (no such file), kIoError (unreadable), kInvalidArgument (anything wrong in the file).
Result<DaemonConfig> LoadDaemonConfig(const std::filesystem::path& path);

/// As LoadDaemonConfig, from text; `name` is the file name the messages carry.
Result<DaemonConfig> LoadDaemonConfigFromString(std::string_view text, std::string_view name);

struct ValidationOptions {
  /// Also require the recorded inputs that a file may leave to the command line: the file of
  /// every replayed radar and of the camera's tum / euroc / video-file source.
  bool require_recorded_inputs = false;
};

/// Every problem of a configuration built or changed in memory (defaults, command-line
/// overrides): ranges, choices, names and conflicts, as the loader checks them, without lines.
std::vector<ConfigError> ValidateDaemonConfig(const DaemonConfig& config,
                                              const ValidationOptions& options = {});

/// `radcald --check-config FILE`: prints every problem of the file, one per line, or
/// "FILE: ok"; returns 0 when the file is valid, 1 otherwise.
int CheckConfig(const std::filesystem::path& path, std::ostream& out);

}  // namespace radcal::daemon
