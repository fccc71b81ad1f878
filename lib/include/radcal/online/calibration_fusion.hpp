// CalibrationFusion: the information-weighted mean of accepted window estimates, so that the active
// calibration gets better the longer the mounting holds.
//
// Each window i gives an estimate x_i with information J_i (the inverse of its covariance on the
// directions it identified, calibration_estimate.hpp). The fused estimate minimises
//   sum_i (x [-] x_i)^T J_i (x [-] x_i),   x [-] y = Minus(x, y) = (Log(R_x R_y^T), t_x - t_y,
//   tau),
// which is solved in the tangent at the current mean: with r_i = x_i [-] x,
//   delta = J^+ sum_i J_i r_i,   x <- x [+] delta (R_cr <- Exp(rot) R_cr),   J = sum_i J_i,
// twice per new window: the second step corrects the first one's linearisation of Log, which for
// the fraction-of-a-degree differences between windows of one mounting is already small.
// Translation and time offset are linear, so for them one step gives the exact weighted mean. The
// fusion keeps only its current mean and J: a new window is fused against the previous fused
// estimate as if that were one window of information J.
//
// Overlapping windows. A daemon calibrates sliding windows, and two windows that share 50 s of
// their 60 s share most of their data: counting both in full would claim information the data do
// not hold, and the fused covariance would shrink without bound on the same minute of driving. So
// a window contributes only the fraction of its time span that no fused window covered yet:
// J_i is scaled by (span of [begin, end] outside the union of the fused windows) / (its span). A
// window entirely inside the union adds nothing, one that does not overlap adds J_i. This assumes
// the information is spread evenly over a window's span, which a window with a still first half
// and a lively second half violates; it never counts any stretch of data twice.
//
// Held directions. A direction a window held at the extrinsic prior adds no information (J_i is 0
// there), and the fused estimate identifies the union of what its windows identified. A direction
// no window identified keeps the first window's value and its variance (the prior's).
//
// Scale. The scale is no property of the mounting: it belongs to the camera egomotion source, whose
// scale drifts and restarts. The fused estimate carries the latest window's scale and variance,
// unfused.
#pragma once

#include <cstddef>
#include <optional>
#include <utility>
#include <vector>

#include "radcal/core/time.hpp"
#include "radcal/online/calibration_estimate.hpp"

namespace radcal::online {

class CalibrationFusion {
 public:
  /// Nothing fused yet.
  CalibrationFusion() = default;
  /// Starts from `first` as if it were the first window (its whole span counts as covered).
  explicit CalibrationFusion(const CalibrationEstimate& first);

  /// Fuses one window. Returns the fraction of its information that was used, in [0, 1].
  double Add(const CalibrationEstimate& window);

  bool empty() const { return !fused_.has_value(); }
  /// The fused estimate; only when !empty() (asserted).
  const CalibrationEstimate& estimate() const;
  /// J, the information of the fused estimate (zero where nothing was identified).
  const TangentMatrix& information() const { return information_; }
  /// Windows given to Add (also those that added nothing), plus the start of the constructor.
  std::size_t windows() const { return windows_; }
  /// The total time covered by the fused windows (their union), camera clock.
  Duration covered() const;

 private:
  std::optional<CalibrationEstimate> fused_;
  TangentMatrix information_ = TangentMatrix::Zero();
  /// Disjoint, sorted intervals [begin, end] of data already fused.
  std::vector<std::pair<Timestamp, Timestamp>> covered_;
  std::size_t windows_ = 0;
};

/// The fraction of [begin, end] outside the sorted, disjoint `covered` intervals, in [0, 1]. A
/// window of zero length counts 1 when outside every interval and 0 when inside one.
double NewFraction(Timestamp begin, Timestamp end,
                   const std::vector<std::pair<Timestamp, Timestamp>>& covered);

}  // namespace radcal::online
