// Test fixtures for the serial driver: a pseudo-terminal standing in for a UART, a temporary
// folder for udev-like symlinks, and a bounded writer that feeds the pty master.
//
// Bytes written to a pty master arrive on the slave through the same terminal line discipline as
// bytes from a USB-serial adapter, so termios settings (raw mode, flow control, echo) matter
// exactly as they do on hardware. Closing the master hangs up the slave: its reads fail with EIO
// and its polls report POLLHUP, the way a USB-serial node behaves when the adapter is unplugged.
#pragma once

#include <fcntl.h>
#include <poll.h>
#include <pty.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <random>
#include <span>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

namespace radcal::serial::testing {

class PseudoTerminal {
 public:
  /// Opens a pty pair; master non-blocking. Check ok() before use.
  PseudoTerminal() {
    if (::openpty(&master_, &slave_, nullptr, nullptr, nullptr) != 0) return;
    char name[128] = {};
    if (::ptsname_r(master_, name, sizeof(name)) != 0) return;
    slave_path_ = name;
    ::fcntl(master_, F_SETFL, ::fcntl(master_, F_GETFL) | O_NONBLOCK);
  }
  PseudoTerminal(const PseudoTerminal&) = delete;
  PseudoTerminal& operator=(const PseudoTerminal&) = delete;
  ~PseudoTerminal() {
    CloseMaster();
    CloseSlave();
  }

  bool ok() const { return master_ >= 0 && slave_ >= 0 && !slave_path_.empty(); }
  int master() const { return master_; }
  /// The test's own slave descriptor: termios settings are per terminal, so it sees what the
  /// driver configured through its descriptor.
  int slave() const { return slave_; }
  const std::string& slave_path() const { return slave_path_; }

  void CloseMaster() {
    if (master_ >= 0) ::close(std::exchange(master_, -1));
  }
  void CloseSlave() {
    if (slave_ >= 0) ::close(std::exchange(slave_, -1));
  }

 private:
  int master_ = -1;
  int slave_ = -1;
  std::string slave_path_;
};

/// Points `link` at `target`, replacing what was there (rename is atomic, like udev's update).
inline bool PointSymlink(const std::filesystem::path& link, const std::string& target) {
  std::error_code ec;
  const std::filesystem::path staged = link.string() + ".new";
  std::filesystem::remove(staged, ec);
  std::filesystem::create_symlink(target, staged, ec);
  if (ec) return false;
  std::filesystem::rename(staged, link, ec);
  return !ec;
}

inline std::vector<std::uint8_t> RandomBytes(std::size_t n, std::mt19937& rng) {
  std::uniform_int_distribution<int> byte(0, 255);
  std::vector<std::uint8_t> out(n);
  for (auto& b : out) b = static_cast<std::uint8_t>(byte(rng));
  return out;
}

/// Writes all of `bytes` to a non-blocking fd in random chunks of 1..max_chunk bytes, waiting
/// for POLLOUT when the pty is full. Gives up (false) at `deadline` or on a write error.
inline bool WriteInRandomChunks(int fd, std::span<const std::uint8_t> bytes, std::size_t max_chunk,
                                std::uint32_t seed,
                                std::chrono::steady_clock::time_point deadline) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<std::size_t> chunk_size(1, max_chunk);
  std::size_t sent = 0;
  while (sent < bytes.size()) {
    const auto now = std::chrono::steady_clock::now();
    if (now >= deadline) return false;
    const std::size_t want = std::min(chunk_size(rng), bytes.size() - sent);
    const ssize_t n = ::write(fd, bytes.data() + sent, want);
    if (n > 0) {
      sent += static_cast<std::size_t>(n);
      continue;
    }
    if (n < 0 && errno != EAGAIN && errno != EINTR) return false;
    pollfd pfd{fd, POLLOUT, 0};
    ::poll(&pfd, 1, 10);
  }
  return true;
}

}  // namespace radcal::serial::testing
