// SystemdNotifier: radcald's messages to systemd (sd_notify(3)), for a Type=notify service.
//
//   READY=1      once the sources are open and the estimator runs;
//   STATUS=...   the state in one line, after every tick ("front: calibrated, ...");
//   WATCHDOG=1   every half watchdog interval, but only while the estimator loop makes progress:
//                a stuck estimator (a deadlock, a source that blocks it) stops the pings, and
//                systemd restarts the service (WatchdogSec=, Restart=on-failure);
//   RELOADING=1  when a reload of the configuration (SIGHUP) begins; READY=1 ends it;
//   STOPPING=1   when shutdown begins.
// Outside systemd (no NOTIFY_SOCKET) every call does nothing. The watchdog runs on a thread of its
// own, fed by Progress() from the estimator's tick.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "radcal/core/time.hpp"

namespace radcal::daemon {

class SystemdNotifier {
 public:
  /// `allowed`: the configuration's daemon.sd_notify; false keeps every call silent.
  explicit SystemdNotifier(bool allowed = true);
  SystemdNotifier(const SystemdNotifier&) = delete;
  SystemdNotifier& operator=(const SystemdNotifier&) = delete;
  ~SystemdNotifier();

  /// True when NOTIFY_SOCKET is set.
  bool enabled() const { return enabled_; }
  /// The watchdog interval systemd asked for (WATCHDOG_USEC for this process), if any.
  std::optional<Duration> watchdog_interval() const { return watchdog_interval_; }

  void Ready();
  void Status(const std::string& line);
  void Stopping();
  /// A reload of the configuration begins; the next Ready() (of the daemon built from the new
  /// configuration) ends it.
  void Reloading();
  /// The estimator loop made progress (a tick ran): the next watchdog ping may go out.
  void Progress() { progress_.fetch_add(1); }

  std::uint64_t watchdog_pings() const { return pings_.load(); }

 private:
  void RunWatchdog();

  bool enabled_ = false;
  std::optional<Duration> watchdog_interval_;
  std::atomic<std::uint64_t> progress_{0};
  std::atomic<std::uint64_t> pings_{0};
  std::mutex mutex_;
  std::condition_variable wake_;
  bool stopping_ = false;
  std::thread watchdog_;
};

}  // namespace radcal::daemon
