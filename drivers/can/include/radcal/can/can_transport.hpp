// CanTransport: the seam between CAN protocol code and wherever frames come from.
//
// Protocol code (the TI reassembler, the recorder) asks a transport for the next frame and is
// told one of three things: here is a frame with its arrival time, nothing arrived within the
// timeout, or the stream is over. It never sees a socket, a file or a clock of its own, so that a
// live SocketCAN interface, a replayed candump log and a scripted fake feed exactly the same code.
// Transports: socketcan_transport.hpp, candump_log_transport.hpp, fake_can_transport.hpp.
#pragma once

#include "radcal/core/result.hpp"
#include "radcal/core/time.hpp"
#include "radcal/io/candump.hpp"

namespace radcal::can {

struct CanReception {
  enum class Kind {
    kFrame,        // `record` holds the frame, its arrival time and interface
    kTimeout,      // nothing within the timeout; ask again
    kEndOfStream,  // no frame will ever come (end of a log or script); every later call says so too
  };
  Kind kind = Kind::kTimeout;
  /// Valid for kFrame. The stamp is the arrival time on the transport's clock: the kernel's
  /// receive time (CLOCK_REALTIME) for SocketCAN, the logged time for a replay.
  io::CandumpRecord record;
};

class CanTransport {
 public:
  virtual ~CanTransport() = default;

  /// Waits at most `timeout` (>= 0) for the next frame. An error (kIoError and the like) means
  /// the transport failed, e.g. the interface went down; the message names the interface.
  virtual Result<CanReception> Receive(Duration timeout) = 0;
};

}  // namespace radcal::can
