// The checks that involve more than one value (a serial radar needs a device, radar names are
// unique, two radars on one CAN bus need distinct offsets, ...), shared by the loader, which
// places each problem on a line of the file, and by ValidateDaemonConfig, which has no file.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "radcal/daemon/daemon_config.hpp"

namespace radcal::daemon::detail {

/// One problem: `key` is the value at fault; `anchors` are the paths whose line in a file places
/// it, best first (the key itself, then what made it necessary, then the enclosing section).
using Report = std::function<void(const std::string& key, const std::vector<std::string>& anchors,
                                  const std::string& message)>;

/// Reports every conflict of `config`. Radars whose name is empty (not given in a file, which the
/// loader reports itself) take no part in the duplicate-name check.
void CheckConsistency(const DaemonConfig& config, bool require_recorded_inputs,
                      const Report& report);

}  // namespace radcal::daemon::detail
