// SerialByteSource: a serial port that survives its device coming and going, delivering stamped
// byte chunks.
//
// A radar on a USB-serial adapter disappears when the cable is pulled, the adapter browns out or
// the sensor reboots, and comes back later, usually under the same udev symlink. A daemon must not
// die or spin when that happens. SerialByteSource owns the port and runs a small state machine,
// one step per Poll(timeout):
//
//   connected     wait for bytes; read what is queued; stamp it; hand it to the sink.
//                 A read error (EIO, ENXIO), a hang-up (POLLHUP, POLLERR) or, when the
//                 line is idle, a device path that no longer names the open device means the
//                 device vanished: close, count a disconnect, log it once, go to `waiting`.
//   waiting       try to open the path when the backoff delay has passed. A failure is counted
//                 (logged once per outage, not once per attempt) and the delay grows by
//                 `backoff_factor` up to `max_backoff`; success resets it to `initial_backoff`.
//
// The first open is attempted by the first Poll(); a device that is absent at start-up is waited
// for exactly like one that vanished. The first attempt after a disconnect waits
// `initial_backoff`, because the node of an unplugged adapter lingers for a moment.
//
// Time: each chunk carries the host arrival time, read from the clock (CLOCK_MONOTONIC unless
// another is injected) as soon as ppoll() reports the port readable, just before the read. The
// bytes that woke the poll had arrived by then (bytes landing in the microseconds between stamp
// and read join the chunk); the first of them may have arrived earlier, by as long as the UART
// driver and the USB bridge held them back (a USB frame of 1 ms, plus the bridge's latency timer,
// 16 ms by default on FTDI chips). Refining this from the sensor's own clock is the decoder's job;
// no decoding or estimation happens here.
//
// Threads: Poll(), Run() and the sink run on one thread (the sink is called from inside Poll()
// and must not call back into the source). RequestStop() and stats() may be called from any
// thread; RequestStop() is also async-signal-safe. After RequestStop() every Poll() returns
// kStopped at once, including one that is already blocked.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "radcal/core/result.hpp"
#include "radcal/core/time.hpp"
#include "radcal/platform/clock.hpp"
#include "radcal/platform/stop_signal.hpp"
#include "radcal/serial/serial_port.hpp"

namespace radcal::serial {

struct SerialByteSourceOptions {
  /// Device node or udev symlink, e.g. /dev/ttyUSB0 or /dev/serial/by-id/usb-...-if01-port0.
  std::string device_path;
  /// Baud rate and exclusivity of every open.
  SerialPortOptions port;
  /// Delay before the first reopen after a loss or a failed open; > 0.
  Duration initial_backoff = std::chrono::milliseconds(100);
  /// Longest delay between reopen attempts; >= initial_backoff.
  Duration max_backoff = std::chrono::seconds(5);
  /// Growth of the delay after each failed attempt; >= 1.
  double backoff_factor = 2.0;
  /// Largest chunk handed to the sink; > 0. At 921600 baud (92 kB/s) 16 KiB is 180 ms of data,
  /// far more than a USB-serial adapter queues between two polls.
  std::size_t read_buffer_bytes = 16 * 1024;
  /// On an idle timeout, check that device_path still names the open device (catches a udev
  /// symlink that was re-pointed while the old descriptor stayed quiet instead of failing).
  bool watch_device_path = true;

  /// False, with every violated condition in *error (if not null).
  bool IsValid(std::string* error) const;
};

struct SerialByteSourceStats {
  std::uint64_t bytes = 0;          // bytes handed to the sink
  std::uint64_t chunks = 0;         // sink calls
  std::uint64_t disconnects = 0;    // losses of an open device
  std::uint64_t reconnects = 0;     // successful opens after a disconnect
  std::uint64_t open_failures = 0;  // failed open attempts (start-up included)
  bool connected = false;
};

/// What one Poll() step ended with.
enum class SourceEvent {
  kData,          // one chunk went to the sink
  kConnected,     // the device was opened (first time or after a disconnect)
  kDisconnected,  // the open device vanished; reopening with backoff
  kTimeout,       // nothing happened before the timeout (connected or still waiting)
  kStopped,       // RequestStop() was called
};

const char* ToString(SourceEvent event);

class SerialByteSource {
 public:
  /// Called with the host arrival time and the bytes of one chunk (valid only during the call).
  using Sink = std::function<void(Timestamp arrival, std::span<const std::uint8_t> bytes)>;
  using Clock = std::function<Timestamp()>;

  /// Validates the options and creates the stop signal; opens nothing yet.
  /// Errors: kInvalidArgument (options, with every reason), kIoError (eventfd).
  static Result<std::unique_ptr<SerialByteSource>> Create(SerialByteSourceOptions options,
                                                          Sink sink,
                                                          Clock clock = platform::MonotonicNow);

  SerialByteSource(const SerialByteSource&) = delete;
  SerialByteSource& operator=(const SerialByteSource&) = delete;
  ~SerialByteSource();

  /// One step of the state machine: returns after the first event, or after `timeout` (>= 0)
  /// when nothing happens. Never blocks longer than `timeout` plus the time of one open().
  SourceEvent Poll(Duration timeout);

  /// Polls until RequestStop(); `poll_timeout` sets how often an idle line checks its path.
  void Run(Duration poll_timeout = std::chrono::milliseconds(200));

  /// Ends Run() and makes every Poll(), even one blocked right now, return kStopped.
  void RequestStop() const noexcept { stop_.Raise(); }

  /// A snapshot of the counters; callable from any thread.
  SerialByteSourceStats stats() const;

  /// Why the last open attempt failed or the device was lost; nullopt when connected or before
  /// the first attempt. Poll thread only.
  const std::optional<Error>& last_error() const { return last_error_; }

  const SerialByteSourceOptions& options() const { return options_; }

 private:
  SerialByteSource(SerialByteSourceOptions options, Sink sink, Clock clock,
                   platform::StopSignal stop);

  SourceEvent PollConnected(std::chrono::steady_clock::time_point deadline);
  SourceEvent HandleLoss(Error error);
  bool TryOpen();  // true when the device was opened

  SerialByteSourceOptions options_;
  Sink sink_;
  Clock clock_;
  platform::StopSignal stop_;
  std::optional<SerialPort> port_;
  std::vector<std::uint8_t> buffer_;

  bool ever_connected_ = false;
  bool outage_logged_ = false;  // one warning per outage, not one per failed attempt
  Duration backoff_;
  std::chrono::steady_clock::time_point next_attempt_;
  std::chrono::steady_clock::time_point outage_start_;
  std::uint64_t outage_attempts_ = 0;
  std::optional<Error> last_error_;

  std::atomic<std::uint64_t> bytes_{0};
  std::atomic<std::uint64_t> chunks_{0};
  std::atomic<std::uint64_t> disconnects_{0};
  std::atomic<std::uint64_t> reconnects_{0};
  std::atomic<std::uint64_t> open_failures_{0};
  std::atomic<bool> connected_{false};
};

}  // namespace radcal::serial
