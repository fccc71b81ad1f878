// StopSignal: a latched, pollable request to stop, so that a thread blocked in poll() wakes at
// once.
//
// A reader thread spends its life blocked in poll() on a serial port. A flag alone cannot end that
// wait early: the thread would notice it only when data arrives or the timeout expires, and a
// quiet device (unplugged, or a radar that is not started) would delay shutdown by a whole
// timeout. StopSignal wraps a Linux eventfd. Every wait of the serial driver polls it next to the
// device, and Raise() makes it readable, which ends those waits immediately. It is never cleared:
// once raised it stays raised, so a wait that starts after Raise() also returns at once and no
// stop request can be lost in a race with the reader entering poll().
//
// Raise() only writes 8 bytes to the eventfd: it is thread-safe and async-signal-safe, so a
// SIGTERM handler may call it.
#pragma once

#include "radcal/core/result.hpp"
#include "radcal/core/time.hpp"

namespace radcal::platform {

class StopSignal {
 public:
  /// Creates the eventfd (non-blocking, close-on-exec). Errors: kIoError with the errno text.
  static Result<StopSignal> Create();

  StopSignal(StopSignal&& other) noexcept;
  StopSignal& operator=(StopSignal&& other) noexcept;
  StopSignal(const StopSignal&) = delete;
  StopSignal& operator=(const StopSignal&) = delete;
  ~StopSignal();

  /// Latches the request and wakes every poll that includes fd(). Thread- and signal-safe.
  void Raise() const noexcept;

  /// True once Raise() has been called (a zero-timeout poll of the eventfd).
  bool raised() const;

  /// Sleeps up to `timeout` (>= 0), returning early, with true, once raised: the interruptible
  /// sleep of a reconnect backoff.
  bool WaitFor(Duration timeout) const;

  /// Readable (POLLIN) once raised; for callers that poll it next to their own descriptors.
  int fd() const { return fd_; }

 private:
  explicit StopSignal(int fd) : fd_(fd) {}

  int fd_ = -1;
};

}  // namespace radcal::platform
