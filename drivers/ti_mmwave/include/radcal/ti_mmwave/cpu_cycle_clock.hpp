// CpuCycleClock: frame stamps from the sensor's cycle counter instead of the host's read times.
//
// A host stamps a UART frame when its read() returns, which is late by a random amount: USB
// latency timers, scheduling, reads that collect several frames at once. The SDK 3.x header also
// carries timeCpuCycles, the 32-bit cycle counter of the processor that built the frame (the R4F at
// 200 MHz on xwr18xx/xwr68xx; it wraps every 21.5 s there). The counter does not jitter, so
//   host_arrival_i = offset + cycles_i / rate + latency_i,   latency_i >= 0,
// and the jitter-free stamp is the LOWER envelope of host time against unwrapped cycles.
//
// The fit is online and causal over a sliding window of recent frames. Least squares would be
// pulled up and tilted by the late stamps; instead the line is the lower-envelope fit of one-way
// delay estimation (Moon, Skelly, Towsley 1999): the line below every point that minimises the sum
// of vertical distances, a linear program whose optimum is the edge of the lower convex hull above
// the mean cycle count, found in O(window). Late stamps lie above the hull and cannot move it; its
// error shrinks like 1/N instead of 1/sqrt(N). The refined stamp is the line at the frame's own
// cycles: the earliest arrival consistent with the counter, i.e. host time minus jitter, keeping
// the fixed part of the latency. It is never later than the host stamp. Until min_samples frames
// are in the window the host arrival is returned unchanged. An early stamp (a host clock stepping
// back a little) would pull the line down until it leaves the window; a large step restarts the
// fit.
//
// Unwrapping adds uint32(c_i - c_{i-1}) and, when the host says more time has passed than one
// wrap period, the whole number of wraps that makes the two agree. If they still disagree by more
// than max_disagreement (a sensor reset, a host clock step), the window restarts.
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <optional>
#include <string>

#include "radcal/core/time.hpp"

namespace radcal::ti_mmwave {

struct CpuCycleClockOptions {
  /// Frames in the fit: long enough that the smallest latency in it is near zero, short enough
  /// that the crystal's drift stays linear (128 frames = 12.8 s at 10 Hz).
  std::size_t window = 128;
  /// Frames before the first refined stamp.
  std::size_t min_samples = 16;
  /// Counter rate before one is estimated, for unwrapping across gaps (200 MHz: R4F of
  /// xwr18xx/68xx).
  double nominal_cycles_per_second = 200e6;
  /// Host and counter disagreeing by more than this between two frames restarts the fit.
  Duration max_disagreement = std::chrono::milliseconds(500);

  bool IsValid(std::string* error) const;
};

class CpuCycleClock {
 public:
  /// options must be valid (asserted).
  explicit CpuCycleClock(CpuCycleClockOptions options = {});

  /// Adds one frame and returns its refined stamp (see the header comment).
  Timestamp Refine(std::uint32_t time_cpu_cycles, Timestamp host_arrival);

  /// Times the fit restarted because host and counter disagreed.
  std::uint64_t restarts() const { return restarts_; }
  /// Current counter rate estimate; empty before min_samples frames.
  std::optional<double> cycles_per_second() const { return cycles_per_second_; }

 private:
  struct Sample {
    std::int64_t cycles;  // unwrapped
    Timestamp host;
  };

  CpuCycleClockOptions options_;
  std::deque<Sample> window_;
  std::optional<std::uint32_t> last_raw_cycles_;
  std::int64_t unwrapped_cycles_ = 0;
  std::optional<double> cycles_per_second_;
  std::uint64_t restarts_ = 0;
};

}  // namespace radcal::ti_mmwave
