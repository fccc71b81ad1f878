// CeresSplineHelper: evaluates SO(3) and R^N B-splines of order K inside Ceres cost functors.
//
// Ceres hands a cost functor raw parameter blocks, of type double during plain evaluation and
// ceres::Jet under autodiff. The helper reads them in place through Eigen::Map, in the layout
// that the rest of radcal gives them:
//   - an SO(3) control point is an Eigen quaternion, 4 numbers in memory order [x y z w], kept on
//     the manifold by ceres::EigenQuaternionManifold (a LEFT perturbation, Exp(delta) q);
//   - an R^N control point is N numbers.
// It owns nothing and changes nothing: it only knows the time layout of the span of consecutive
// control points that a functor was given (time of the first one, spacing, count).
//
// Time shift: a radar measurement stamped t is evaluated at t + tau with tau (seconds) an unknown,
// hence a Jet. The segment is chosen from the scalar part of t + tau, and the normalised time u is
// formed as a T from the exact integer remainder plus tau, so d/dtau flows through the basis
// polynomials. Evaluation returns false when t + tau falls outside the span; the functor then
// returns false and Ceres rejects the step. A span of more than K control points leaves room for
// tau to move the evaluation across segment boundaries during the solve.
//
// The arithmetic is So3Segment / SplineBasis, the same code as So3Spline and VectorSpline run on
// double, so the runtime spline and a cost functor see the same curve.
#pragma once

#include <ceres/jet.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cassert>
#include <cmath>
#include <cstdint>

#include "radcal/core/time.hpp"
#include "radcal/geometry/quaternion.hpp"
#include "radcal/geometry/so3.hpp"
#include "radcal/spline/knot_grid.hpp"
#include "radcal/spline/so3_segment.hpp"
#include "radcal/spline/spline_basis.hpp"

namespace radcal::spline {

namespace detail {
inline double ScalarPart(double x) {
  return x;
}
template <typename T, int N>
double ScalarPart(const ceres::Jet<T, N>& x) {
  return ScalarPart(x.a);
}
}  // namespace detail

template <int K = 4>
class CeresSplineHelper {
  static_assert(K >= 4);

 public:
  static constexpr int kOrder = K;
  static constexpr int kQuaternionSize = 4;

  /// A span of num_knots consecutive control points; the first is tied to knot time t0.
  CeresSplineHelper(Timestamp t0, Duration dt, int num_knots)
      : grid_(t0, dt), num_knots_(num_knots) {
    assert(num_knots >= K);
  }

  const KnotGrid& grid() const { return grid_; }
  int num_knots() const { return num_knots_; }

  /// One SO(3) segment at normalised time u: knots[0..K-1] point to the K supporting quaternions.
  template <int Derivatives, typename T>
  static void EvaluateSo3Segment(T const* const* knots, const T& u, double inv_dt_s,
                                 bool with_rotation, So3Kinematics<T>* out) {
    std::array<geometry::Vector3<T>, K - 1> phi;
    for (int j = 1; j < K; ++j) {
      const Eigen::Map<const Eigen::Quaternion<T>> q_prev(knots[j - 1]);
      const Eigen::Map<const Eigen::Quaternion<T>> q_next(knots[j]);
      // LogQuaternion ignores |q| and picks the shorter of +-q, so neither the norm of the
      // blocks nor their sign matters.
      phi[j - 1] = geometry::LogQuaternion<T>(q_prev.conjugate() * q_next);
    }
    const Eigen::Map<const Eigen::Quaternion<T>> q_first(knots[0]);
    const geometry::Matrix3<T> R_first = with_rotation
                                             ? geometry::RotationMatrixFromQuaternion<T>(q_first)
                                             : geometry::Matrix3<T>::Identity();
    spline::EvaluateSo3Segment<K, Derivatives, T>(R_first, phi, u, inv_dt_s, with_rotation, out);
  }

  /// Derivative-th time derivative of one R^N segment at normalised time u.
  template <int Derivative, int N, typename T>
  static void EvaluateVectorSegment(T const* const* knots, const T& u, double inv_dt_s,
                                    Eigen::Matrix<T, N, 1>* out) {
    std::array<T, K> w;
    SplineBasis<K>::template Weights<Derivative, false>(u, inv_dt_s, w.data());
    out->setZero();
    for (int j = 0; j < K; ++j) {
      const Eigen::Map<const Eigen::Matrix<T, N, 1>> p(knots[j]);
      *out += w[j] * p;
    }
  }

  /// Index (within the span) of the first control point supporting t + tau_s, or -1 if t + tau_s
  /// is not inside the span's domain [t0, t0 + (num_knots - K + 1) dt). The normalised time is
  /// written to *u (its scalar part is in [0, 1) up to rounding).
  template <typename T>
  int Locate(Timestamp t, const T& tau_s, T* u) const {
    const std::int64_t offset_ns = t.ns() - grid_.t0().ns();
    const double shifted_ns = static_cast<double>(offset_ns) + detail::ScalarPart(tau_s) * 1e9;
    if (!std::isfinite(shifted_ns)) return -1;
    const double segment = std::floor(shifted_ns / static_cast<double>(grid_.dt_ns()));
    if (segment < 0.0 || segment > static_cast<double>(num_knots_ - K)) return -1;
    const std::int64_t index = static_cast<std::int64_t>(segment);
    // Exact integer remainder; only the part below one segment, plus tau, enters floating point.
    const std::int64_t remainder_ns = offset_ns - index * grid_.dt_ns();
    *u = (T(static_cast<double>(remainder_ns) * 1e-9) + tau_s) * grid_.inv_dt_s();
    return static_cast<int>(index);
  }

  /// SO(3) quantities at t + tau_s. knots: the span's num_knots quaternion blocks.
  template <int Derivatives, typename T>
  bool EvaluateSo3(T const* const* knots, Timestamp t, const T& tau_s, So3Kinematics<T>* out,
                   bool with_rotation = true) const {
    T u;
    const int start = Locate(t, tau_s, &u);
    if (start < 0) return false;
    EvaluateSo3Segment<Derivatives, T>(knots + start, u, grid_.inv_dt_s(), with_rotation, out);
    return true;
  }

  /// Derivative-th time derivative of an R^N spline at t + tau_s. knots: the span's blocks.
  template <int Derivative, int N, typename T>
  bool EvaluateVector(T const* const* knots, Timestamp t, const T& tau_s,
                      Eigen::Matrix<T, N, 1>* out) const {
    T u;
    const int start = Locate(t, tau_s, &u);
    if (start < 0) return false;
    EvaluateVectorSegment<Derivative, N, T>(knots + start, u, grid_.inv_dt_s(), out);
    return true;
  }

 private:
  KnotGrid grid_;
  int num_knots_;
};

}  // namespace radcal::spline
