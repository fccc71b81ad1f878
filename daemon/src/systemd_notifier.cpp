#include "radcal/daemon/systemd_notifier.hpp"

#include <spdlog/spdlog.h>
#include <systemd/sd-daemon.h>

#include <cstdlib>

namespace radcal::daemon {

SystemdNotifier::SystemdNotifier(bool allowed) {
  const char* socket = std::getenv("NOTIFY_SOCKET");
  enabled_ = allowed && socket != nullptr && socket[0] != '\0';
  if (!enabled_) return;
  std::uint64_t usec = 0;
  // > 0 only when WATCHDOG_USEC is set and WATCHDOG_PID is unset or this process.
  if (::sd_watchdog_enabled(/*unset_environment=*/0, &usec) > 0 && usec > 0) {
    watchdog_interval_ = std::chrono::microseconds(usec);
    watchdog_ = std::thread([this] { RunWatchdog(); });
  }
}

SystemdNotifier::~SystemdNotifier() {
  {
    const std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  if (watchdog_.joinable()) watchdog_.join();
}

void SystemdNotifier::Ready() {
  if (enabled_) ::sd_notify(0, "READY=1");
}

void SystemdNotifier::Status(const std::string& line) {
  if (enabled_) ::sd_notify(0, ("STATUS=" + line).c_str());
}

void SystemdNotifier::Stopping() {
  if (enabled_) ::sd_notify(0, "STOPPING=1");
}

void SystemdNotifier::Reloading() {
  if (enabled_) ::sd_notify(0, "RELOADING=1");
}

void SystemdNotifier::RunWatchdog() {
  const Duration half = *watchdog_interval_ / 2;
  std::uint64_t seen = progress_.load();
  std::unique_lock lock(mutex_);
  while (!wake_.wait_for(lock, half, [this] { return stopping_; })) {
    const std::uint64_t now = progress_.load();
    if (now == seen) {
      spdlog::warn("watchdog: the estimator made no progress for {:.1f} s; not pinging systemd",
                   ToSeconds(half));
      continue;
    }
    seen = now;
    ::sd_notify(0, "WATCHDOG=1");
    pings_.fetch_add(1);
  }
}

}  // namespace radcal::daemon
