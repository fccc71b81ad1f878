#include "radcal/online/calibration_fusion.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cassert>

namespace radcal::online {
namespace {

// Gauss-Newton steps per fused window (see the header).
constexpr int kIterations = 2;

// B (B^T J B)^-1 B^T: the inverse of J on the subspace with orthonormal basis B.
TangentMatrix InverseOn(const TangentMatrix& J, const TangentBasis& B) {
  if (B.cols() == 0) return TangentMatrix::Zero();
  const Eigen::MatrixXd reduced = B.transpose() * J * B;
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(reduced);
  const Eigen::MatrixXd inverse = ldlt.solve(Eigen::MatrixXd::Identity(B.cols(), B.cols()));
  const TangentMatrix full = B * inverse * B.transpose();
  return 0.5 * (full + full.transpose());
}

// Adds [begin, end] to the sorted, disjoint intervals, merging what it touches.
void Cover(Timestamp begin, Timestamp end, std::vector<std::pair<Timestamp, Timestamp>>* covered) {
  std::vector<std::pair<Timestamp, Timestamp>> merged;
  merged.reserve(covered->size() + 1);
  bool placed = false;
  for (const auto& interval : *covered) {
    if (interval.second < begin) {
      merged.push_back(interval);
    } else if (end < interval.first) {
      if (!placed) merged.emplace_back(begin, end);
      placed = true;
      merged.push_back(interval);
    } else {
      begin = std::min(begin, interval.first);
      end = std::max(end, interval.second);
    }
  }
  if (!placed) merged.emplace_back(begin, end);
  *covered = std::move(merged);
}

}  // namespace

double NewFraction(Timestamp begin, Timestamp end,
                   const std::vector<std::pair<Timestamp, Timestamp>>& covered) {
  if (end <= begin) {
    for (const auto& [b, e] : covered) {
      if (b <= begin && begin <= e) return 0.0;
    }
    return 1.0;
  }
  Duration overlap(0);
  for (const auto& [b, e] : covered) {
    const Timestamp from = std::max(begin, b);
    const Timestamp to = std::min(end, e);
    if (from < to) overlap += to - from;
  }
  const double span = ToSeconds(end - begin);
  return std::clamp((span - ToSeconds(overlap)) / span, 0.0, 1.0);
}

CalibrationFusion::CalibrationFusion(const CalibrationEstimate& first)
    : fused_(first),
      information_(first.Information()),
      covered_{{first.window_begin, first.window_end}},
      windows_(1) {}

const CalibrationEstimate& CalibrationFusion::estimate() const {
  assert(fused_.has_value());
  return *fused_;
}

Duration CalibrationFusion::covered() const {
  Duration total(0);
  for (const auto& [b, e] : covered_) total += e - b;
  return total;
}

double CalibrationFusion::Add(const CalibrationEstimate& window) {
  ++windows_;
  if (!fused_) {
    fused_ = window;
    information_ = window.Information();
    covered_ = {{window.window_begin, window.window_end}};
    return 1.0;
  }
  const double fraction = NewFraction(window.window_begin, window.window_end, covered_);
  Cover(window.window_begin, window.window_end, &covered_);
  const CalibrationEstimate previous = *fused_;
  CalibrationEstimate fused = previous;
  fused.window_begin = std::min(previous.window_begin, window.window_begin);
  fused.window_end = std::max(previous.window_end, window.window_end);
  // The scale belongs to the egomotion source: the latest window's, unfused.
  fused.scale = window.scale;
  fused.scale_estimated = window.scale_estimated;
  fused.scale_variance = window.scale_variance;

  if (fraction > 0.0) {
    const TangentMatrix J_window = fraction * window.Information();
    const TangentMatrix J = information_ + J_window;
    const TangentBasis basis = UnionSubspace(previous.identified_basis, window.identified_basis);
    const TangentMatrix J_inverse = InverseOn(J, basis);
    for (int i = 0; i < kIterations; ++i) {
      const Tangent gradient =
          information_ * Minus(previous, fused) + J_window * Minus(window, fused);
      PlusInPlace(J_inverse * gradient, &fused);
    }
    // What no window identified keeps the previous covariance (the prior's), uncorrelated.
    const TangentMatrix outside = TangentMatrix::Identity() - basis * basis.transpose();
    fused.covariance = J_inverse + outside * previous.covariance * outside;
    fused.covariance = (0.5 * (fused.covariance + fused.covariance.transpose())).eval();
    fused.identified_basis = basis;
    fused.held_directions.clear();
    for (const calib::HeldDirection& held : previous.held_directions) {
      Tangent direction = Tangent::Zero();
      direction.segment<3>(held.kind == calib::HeldDirection::Kind::kRotation ? 0 : 3) =
          held.direction_c;
      if ((basis.transpose() * direction).norm() < 0.5) fused.held_directions.push_back(held);
    }
    information_ = 0.5 * (J + J.transpose());
  }
  fused_ = std::move(fused);
  return fraction;
}

}  // namespace radcal::online
