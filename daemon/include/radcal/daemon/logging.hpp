// Logging of radcald: spdlog to stderr, in the form the systemd journal reads best.
//
// Under systemd (JOURNAL_STREAM set: stderr is connected to the journal) every line starts with
// its syslog priority as "<N>" (sd-daemon(3)), which the journal takes as the line's priority, and
// carries no timestamp of its own (the journal stamps every line). Elsewhere (a terminal, a test)
// lines carry a timestamp and the level name.
#pragma once

#include <spdlog/common.h>

#include <cstdlib>
#include <string>

#include "radcal/daemon/daemon_config.hpp"

namespace radcal::daemon {

/// The syslog priority of a spdlog level (trace and debug 7, info 6, warn 4, error 3, critical 2).
int SyslogPriority(spdlog::level::level_enum level);

spdlog::level::level_enum ToSpdlogLevel(LogLevel level);

/// True when stderr goes to the journal: JOURNAL_STREAM names stderr's device and inode.
bool StderrIsJournal();

/// Sets the default logger's level and pattern as described above.
void SetUpLogging(LogLevel level);

}  // namespace radcal::daemon
