// SerialPort: one open UART (a USB-serial adapter, an on-board UART, a pseudo-terminal) in raw
// mode, read without blocking.
//
// A TI mmWave sensor streams binary frames on its data UART at 921600 baud. Linux puts a terminal
// line discipline between that wire and read(): by default it echoes, translates CR to NL,
// swallows XON/XOFF (0x11/0x13) as flow control, strips bit 8 and buffers lines. Any of these
// corrupts a binary stream, so Open() puts the line in raw mode (cfmakeraw) and then spells out
// what matters here: 8 data bits, no parity, one stop bit (8N1), no hardware (CRTSCTS) or software
// (IXON/IXOFF) flow control, CLOCAL (ignore modem control lines, so a missing DCD neither blocks
// the open nor hangs up the line) and CREAD (enable the receiver). VMIN = 0 and VTIME = 0 make
// read() return whatever is queued without waiting; the waiting happens in ppoll(), which also
// watches a StopSignal, so a reader blocks in exactly one place and can always be woken.
//
// The baud rate must be one of the rates termios can name (B9600 ... B4000000); other rates
// (TI's 3125000, for instance) would need the termios2/BOTHER interface and are rejected with a
// clear error rather than silently rounded. The descriptor is opened O_NONBLOCK (an open never
// waits for a carrier), O_NOCTTY (a radar port never becomes the controlling terminal) and
// O_CLOEXEC (a child process does not inherit it). With `exclusive` the port is put in TIOCEXCL
// mode so that a second open by another program fails with EBUSY instead of stealing half of the
// bytes (the kernel lets root bypass this). Bytes already queued when the port is opened were
// received under the old settings and are discarded.
//
// Errors are values: every failure is an Error that names the path, the operation and the errno
// text. A read that fails with EIO/ENXIO, a hang-up (POLLHUP/POLLERR) and a device
// path that no longer names the open device all mean that the device vanished (a USB unplug);
// the caller closes the port and reopens the path later (SerialByteSource does this).
#pragma once

#include <sys/types.h>

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "radcal/core/result.hpp"
#include "radcal/core/time.hpp"
#include "radcal/platform/stop_signal.hpp"

namespace radcal::serial {

/// The baud rates that termios names on Linux, ascending.
const std::vector<std::uint32_t>& SupportedBaudRates();

/// True when `baud` is one of SupportedBaudRates().
bool IsSupportedBaudRate(std::uint32_t baud);

struct SerialPortOptions {
  /// Line rate in bit/s; TI mmWave data ports run at 921600. Must be in SupportedBaudRates().
  std::uint32_t baud_rate = 921600;
  /// Put the port in exclusive mode (TIOCEXCL): other non-root opens fail with EBUSY.
  bool exclusive = true;

  /// False, with the reason in *error (if not null), when baud_rate is unsupported.
  bool IsValid(std::string* error) const;
};

/// What a wait on the port ended with.
enum class WaitResult {
  kReadable,  // bytes are queued (after a hang-up: until the last of them is read)
  kTimeout,   // nothing arrived before the timeout
  kStopped,   // the platform::StopSignal is raised
};

class SerialPort {
 public:
  /// Opens `path` (a device node or a symlink to one) and configures it raw 8N1 at
  /// options.baud_rate. Errors: kInvalidArgument (unsupported baud, not a terminal), kNotFound
  /// (no such file or device), kIoError (permission, busy, termios refused), each naming the path.
  static Result<SerialPort> Open(const std::string& path, const SerialPortOptions& options);

  SerialPort(SerialPort&& other) noexcept;
  SerialPort& operator=(SerialPort&& other) noexcept;
  SerialPort(const SerialPort&) = delete;
  SerialPort& operator=(const SerialPort&) = delete;
  ~SerialPort();

  /// Waits up to `timeout` (>= 0) until bytes are queued or `stop` (if not null) is raised; a
  /// raised stop wins over queued bytes. Retries after EINTR with the remaining time. A hang-up
  /// (POLLHUP/POLLERR) still yields kReadable while bytes remain queued, so none are lost.
  /// Errors: kIoError when the device hung up or failed with nothing left to read (the device
  /// vanished), or when ppoll fails.
  Result<WaitResult> Wait(Duration timeout, const platform::StopSignal* stop) const;

  /// Reads what is queued into `buffer` (non-empty) without blocking: the byte count, 0 when
  /// nothing is queued (with VMIN = VTIME = 0 a terminal read returns 0 rather than EAGAIN, so 0 is
  /// not end of file here; a hang-up is reported by Wait()). Errors: kIoError on a failed read
  /// (EIO, ENXIO: the device vanished).
  Result<std::size_t> ReadAvailable(std::span<std::uint8_t> buffer) const;

  /// Ok while `path()` still names the open device; kNotFound when the path is gone, kIoError when
  /// it now names another device (a replugged adapter got a new node behind the same symlink).
  Status CheckPathStillNamesDevice() const;

  const std::string& path() const { return path_; }
  std::uint32_t baud_rate() const { return baud_rate_; }

 private:
  SerialPort(int fd, std::string path, std::uint32_t baud_rate, bool exclusive, dev_t device);

  int fd_ = -1;
  std::string path_;
  std::uint32_t baud_rate_ = 0;
  bool exclusive_ = false;  // TIOCEXCL was set: cleared on close, so a later open is not refused
  dev_t device_ = 0;  // st_rdev of the open node, to notice a path that now names another device
};

}  // namespace radcal::serial
