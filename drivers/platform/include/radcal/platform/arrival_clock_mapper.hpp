// ArrivalClockMapper: stamps of a source's own clock put on the host's CLOCK_MONOTONIC by their
// arrival.
//
// A pose published over LCM by another program carries the stamp of that program's clock (a SLAM
// system's camera driver, a GNSS receiver, a wall clock on another computer), with an unknown and
// possibly large offset to the host's monotonic clock and a rate that differs by a few ppm (NTP
// slews a wall clock by up to 500 ppm). Each message also has its host arrival time, late by the
// transport's latency, which is never negative:
//   arrival_i - stamp_i = offset(stamp_i) + latency_i,   latency_i >= 0,
// so the offset is the LOWER envelope of arrival minus stamp, the same one-way-delay line that
// ti_mmwave::CpuCycleClock fits to a cycle counter (lower_envelope.hpp). The mapped stamp is
// stamp + offset(stamp): the earliest arrival consistent with the source's clock, free of the
// jitter, keeping only the fixed part of the latency. That residual is what the calibration's
// time offset `tau` still has to cover.
//
// The fit is causal and bounded: samples fall into bins of `bin_width` of source time, each bin
// keeping its lowest arrival minus stamp (within a bin the drift is far below the jitter), and bins
// older than `horizon` leave the fit, so the cost per sample is O(horizon / bin_width) whatever the
// message rate. Until `min_bins` bins exist the offset is the lowest difference seen so far.
//
// The source's clock may step (a restarted program, a wall clock set by NTP): a stamp not after
// the previous one, a sample below the line by more than `max_disagreement` (the source clock
// jumped ahead), or `late_samples_to_restart` consecutive samples above it by more than that (it
// jumped back; a single late message is only late) restart the fit from that sample. Restarts are
// counted.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <string>

#include "radcal/core/time.hpp"

namespace radcal::platform {

struct ArrivalClockMapperOptions {
  /// Source time over which the offset line is fitted; long enough that the quickest delivery in
  /// it has close to no jitter, short enough that the clocks' drift stays linear.
  Duration horizon = std::chrono::seconds(20);
  /// Source time per bin (> 0, <= horizon).
  Duration bin_width = std::chrono::milliseconds(250);
  /// Bins before the line is fitted (>= 2); before that a constant offset.
  std::size_t min_bins = 8;
  /// A sample this far off the line means the source's clock stepped.
  Duration max_disagreement = std::chrono::milliseconds(500);
  /// Consecutive samples later than max_disagreement that restart the fit (>= 1).
  std::size_t late_samples_to_restart = 5;

  /// False, with every violated condition in *error (if not null).
  bool IsValid(std::string* error) const;
};

class ArrivalClockMapper {
 public:
  /// options must be valid (asserted).
  explicit ArrivalClockMapper(ArrivalClockMapperOptions options = {});

  /// Adds one sample and returns its stamp on the arrival clock (never later than `arrival`).
  Timestamp Map(Timestamp source_stamp, Timestamp arrival);

  /// Times the fit started over because the source's clock stepped.
  std::uint64_t restarts() const { return restarts_; }
  /// Samples since the last restart that arrived later than max_disagreement after the line.
  std::uint64_t late_samples() const { return late_samples_; }

 private:
  struct Bin {
    std::int64_t index;      // (stamp - origin_) / bin_width
    Timestamp stamp;         // source stamp of the bin's lowest sample
    std::int64_t offset_ns;  // its arrival minus stamp
  };

  void Restart();
  /// The offset the current bins give at `stamp` (the constant minimum before min_bins).
  std::int64_t OffsetAt(Timestamp stamp) const;

  ArrivalClockMapperOptions options_;
  std::deque<Bin> bins_;
  Timestamp origin_;  // source stamp of the first sample since the last (re)start
  Timestamp last_stamp_;
  std::size_t consecutive_late_ = 0;
  std::uint64_t restarts_ = 0;
  std::uint64_t late_samples_ = 0;
};

}  // namespace radcal::platform
