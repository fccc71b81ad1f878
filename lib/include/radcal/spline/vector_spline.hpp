// VectorSpline: a uniform B-spline of order K on R^N, the position part of a continuous-time
// trajectory.
//
// The curve on segment s is p(u) = sum_j B_j(u) p_{s+j} (thesis eq. 2.33-2.36, SplineBasis), a
// polynomial of degree K - 1 in time, C^(K-2) continuous across knots. Because the curve is linear
// in its control points, the Jacobian of any derivative with respect to control point s + j is a
// scalar weight times the identity: the Jacobian out-struct stores the first supporting index and K
// weights. Passing nullptr for it (the default) skips the bookkeeping entirely.
//
// Time shift: the calibration evaluates quantities at t + tau with tau unknown. For a vector spline
// d/dtau of the D-th derivative at t + tau is the (D+1)-th derivative at t; Evaluate returns it
// through d_dtau so that the caller gets both from one segment lookup.
//
// Sliding window: PushBack appends a control point at the end; PopFront removes the first one and
// advances t0 by dt. Neither touches the remaining control points, so an estimator can slide the
// window without refitting.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cassert>
#include <cstddef>
#include <cstdint>
#include <deque>

#include "radcal/core/time.hpp"
#include "radcal/spline/knot_grid.hpp"
#include "radcal/spline/spline_basis.hpp"

namespace radcal::spline {

template <int N, int K = 4>
class VectorSpline {
  static_assert(N >= 1);
  static_assert(K >= 4, "order >= 4 keeps acceleration continuous");

 public:
  static constexpr int kOrder = K;
  static constexpr int kDim = N;
  using Vector = Eigen::Matrix<double, N, 1>;

  /// d(quantity) / d(control point start_idx + j) = weight[j] * Identity(N).
  struct Jacobian {
    std::size_t start_idx = 0;
    std::array<double, K> weight{};
  };

  VectorSpline(Timestamp t0, Duration dt) : grid_(t0, dt) {}

  const KnotGrid& grid() const { return grid_; }
  Timestamp t0() const { return grid_.t0(); }
  Duration dt() const { return grid_.dt(); }
  std::int64_t dt_ns() const { return grid_.dt_ns(); }
  /// End of the half-open domain [t0, end_time()); equal to t0 while there are fewer than K knots.
  Timestamp end_time() const { return grid_.KnotTime(num_segments()); }
  bool Contains(Timestamp t) const { return t >= t0() && t < end_time(); }

  std::size_t num_knots() const { return knots_.size(); }
  std::size_t num_segments() const { return knots_.size() >= K ? knots_.size() - K + 1 : 0; }
  const Vector& knot(std::size_t i) const { return knots_[i]; }
  const std::deque<Vector>& knots() const { return knots_; }

  void SetKnot(std::size_t i, const Vector& p) { knots_[i] = p; }
  void PushBack(const Vector& p) { knots_.push_back(p); }
  /// Removes the first control point and moves t0 one knot later; the others are untouched.
  void PopFront() {
    assert(!knots_.empty());
    knots_.pop_front();
    grid_.AdvanceOneKnot();
  }
  void PopBack() {
    assert(!knots_.empty());
    knots_.pop_back();
  }

  /// Derivative-th time derivative (units: knot units / s^Derivative) at t, Contains(t) required.
  /// J: weights of the supporting control points. d_dtau: derivative with respect to a time shift
  /// tau of the same quantity evaluated at t + tau, at tau = 0 (the next derivative).
  template <int Derivative = 0>
  Vector Evaluate(Timestamp t, Jacobian* J = nullptr, Vector* d_dtau = nullptr) const {
    static_assert(Derivative >= 0 && Derivative < K);
    assert(Contains(t));
    const SegmentPosition seg = grid_.Locate(t);
    std::array<double, K> w;
    SplineBasis<K>::template Weights<Derivative, false>(seg.u, grid_.inv_dt_s(), w.data());
    Vector value = Vector::Zero();
    for (int j = 0; j < K; ++j) value += w[j] * knots_[seg.index + j];
    if (J != nullptr) {
      J->start_idx = seg.index;
      J->weight = w;
    }
    if (d_dtau != nullptr) {
      SplineBasis<K>::template Weights<Derivative + 1, false>(seg.u, grid_.inv_dt_s(), w.data());
      d_dtau->setZero();
      for (int j = 0; j < K; ++j) *d_dtau += w[j] * knots_[seg.index + j];
    }
    return value;
  }

  Vector Value(Timestamp t, Jacobian* J = nullptr) const { return Evaluate<0>(t, J); }
  Vector FirstDerivative(Timestamp t, Jacobian* J = nullptr) const { return Evaluate<1>(t, J); }
  Vector SecondDerivative(Timestamp t, Jacobian* J = nullptr) const { return Evaluate<2>(t, J); }

 private:
  KnotGrid grid_;
  std::deque<Vector> knots_;
};

template <int K = 4>
using R3Spline = VectorSpline<3, K>;

}  // namespace radcal::spline
