// KnotGrid: the uniform time grid under a B-spline.
//
// Control point i of a uniform B-spline is tied to knot time t0 + i dt. Segment s covers
// [t0 + s dt, t0 + (s + 1) dt) and is shaped by control points s .. s + K - 1, so a spline with n
// control points has n - K + 1 segments and is defined on the half-open interval
// [t0, t0 + (n - K + 1) dt). Time stays in integer nanoseconds until the very last step, where the
// offset inside the segment becomes the normalised time u in [0, 1): a query at a Unix-epoch stamp
// loses nothing to rounding, because only the remainder (< dt) is ever converted to double.
#pragma once

#include <cassert>
#include <cstddef>
#include <cstdint>

#include "radcal/core/time.hpp"

namespace radcal::spline {

/// Where a time falls on the grid: segment index and normalised time u in [0, 1).
struct SegmentPosition {
  std::size_t index = 0;
  double u = 0.0;
};

class KnotGrid {
 public:
  KnotGrid(Timestamp t0, Duration dt) : t0_(t0), dt_ns_(dt.count()) { assert(dt_ns_ > 0); }

  Timestamp t0() const { return t0_; }
  Duration dt() const { return Duration(dt_ns_); }
  std::int64_t dt_ns() const { return dt_ns_; }
  double dt_s() const { return static_cast<double>(dt_ns_) * 1e-9; }
  double inv_dt_s() const { return 1e9 / static_cast<double>(dt_ns_); }

  /// Time of knot i.
  Timestamp KnotTime(std::size_t i) const {
    return Timestamp(t0_.ns() + static_cast<std::int64_t>(i) * dt_ns_);
  }

  /// Segment containing t (t >= t0 is the caller's precondition).
  SegmentPosition Locate(Timestamp t) const {
    const std::int64_t offset_ns = t.ns() - t0_.ns();
    assert(offset_ns >= 0);
    const std::int64_t index = offset_ns / dt_ns_;
    const std::int64_t remainder_ns = offset_ns - index * dt_ns_;
    return {static_cast<std::size_t>(index),
            static_cast<double>(remainder_ns) / static_cast<double>(dt_ns_)};
  }

  /// Moves the grid one knot later: what dropping the first control point does to the spline.
  void AdvanceOneKnot() { t0_ = Timestamp(t0_.ns() + dt_ns_); }

 private:
  Timestamp t0_;
  std::int64_t dt_ns_;
};

}  // namespace radcal::spline
