// Live radars as sources: TI mmWave frames from a UART on a serial device, and from the TI CAN /
// CAN-FD scheme through a CanTransport (SocketCAN in production). Both run their driver on the
// source's thread, hand decoded frames to a queue that drops the oldest frame when the consumer
// falls behind (a driver never blocks), count every problem by name under the source's errors,
// and never stop on bad input or a lost device: they reopen it with a growing back-off.
//
// Time: every frame leaves on host CLOCK_MONOTONIC.
//   serial  chunks are stamped on the monotonic clock when ppoll reports them; the decoder places
//           each frame at the arrival of its first byte (line rate from the chunk's start) or,
//           with refine_stamps, at its CpuCycleClock estimate (ti_mmwave/uart_frame_decoder.hpp).
//   CAN     SocketCAN's kernel receive stamps are CLOCK_REALTIME. Each one is mapped with the
//           realtime-minus-monotonic offset sampled at its receipt (RealtimeStampMapper), so an
//           NTP step of the wall clock moves the offset, not the mapped stamps: the window is not
//           torn. Several radars share a bus through the sensor offset of their identifiers
//           (ti_can_options.hpp); each source passes only its own sensor's frames.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "radcal/can/can_transport.hpp"
#include "radcal/can/ti_can_options.hpp"
#include "radcal/core/result.hpp"
#include "radcal/core/time.hpp"
#include "radcal/platform/clock.hpp"
#include "radcal/serial/serial_byte_source.hpp"
#include "radcal/sources/queued_source.hpp"
#include "radcal/ti_mmwave/uart_frame_decoder.hpp"

namespace radcal::sources {

/// The host's two clocks; a seam so that a test can step the wall clock.
struct HostClocks {
  std::function<Timestamp()> monotonic = platform::MonotonicNow;
  std::function<Timestamp()> realtime = platform::RealtimeNow;
};

/// CLOCK_REALTIME stamps taken moments ago (kernel receive stamps) on CLOCK_MONOTONIC, with the
/// two clocks' offset read at each call. A stamp that maps into the future or more than `max_age`
/// into the past was taken on the other side of a wall-clock step (the step fell between the
/// kernel's stamp and its reading): it is replaced by the monotonic time of its reading and
/// counted.
class RealtimeStampMapper {
 public:
  explicit RealtimeStampMapper(HostClocks clocks,
                               Duration max_age = std::chrono::milliseconds(500));

  Timestamp Map(Timestamp realtime_stamp);

  /// Stamps replaced by their reading time.
  std::uint64_t implausible_stamps() const { return implausible_stamps_; }

 private:
  HostClocks clocks_;
  Duration max_age_;
  std::uint64_t implausible_stamps_ = 0;
};

struct SerialRadarSourceOptions {
  serial::SerialByteSourceOptions serial;
  ti_mmwave::UartDecoderOptions decoder;
  /// Longest time between two looks at a stop request.
  Duration poll_timeout = std::chrono::milliseconds(50);
  /// Decoded frames held for the consumer (drop-oldest).
  std::size_t capacity = 256;

  /// False, with every violated condition in *error (if not null).
  bool IsValid(std::string* error) const;
};

/// Opens the serial device once (so that a wrong path is reported at start-up), then reads it on
/// the source's thread; a device lost later is reopened with the back-off of serial_options.
/// Errors: kInvalidArgument (options), the first open's error ("serial /dev/x: ...").
Result<std::unique_ptr<RadarSource>> OpenSerialRadarSource(
    SerialRadarSourceOptions options,
    serial::SerialByteSource::Clock clock = platform::MonotonicNow);

/// Opens a transport; called at start and again after the transport failed.
using CanTransportOpener = std::function<Result<std::unique_ptr<can::CanTransport>>()>;

struct CanRadarSourceOptions {
  /// For the health display, e.g. "can can0 (fd, sensor offset 0x100)".
  std::string description;
  can::TiCanOptions ti_can;
  CanTransportOpener open_transport;
  /// True when the transport stamps on CLOCK_REALTIME (SocketCAN); false for a monotonic one.
  bool realtime_stamps = true;
  HostClocks clocks;
  Duration receive_timeout = std::chrono::milliseconds(50);
  /// Reopen back-off after a transport failure: initial > 0, max >= initial, factor >= 1.
  Duration initial_backoff = std::chrono::milliseconds(100);
  Duration max_backoff = std::chrono::seconds(5);
  double backoff_factor = 2.0;
  std::size_t capacity = 256;

  bool IsValid(std::string* error) const;
};

/// Opens the transport once (errors: kInvalidArgument for the options, the opener's error), then
/// receives on the source's thread. A transport that ends its stream (a script, a log) ends the
/// source; one that fails is reopened with back-off.
Result<std::unique_ptr<RadarSource>> OpenCanRadarSource(CanRadarSourceOptions options);

}  // namespace radcal::sources
