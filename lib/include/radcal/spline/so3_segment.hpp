// So3Segment: rotation and body-frame angular derivatives on one segment of a cumulative SO(3)
// B-spline, from the segment's first control point and the K - 1 relative rotations that follow it.
//
// A cumulative B-spline on SO(3) (thesis eq. 2.37, Sommer et al. 2020) is
//
//   R(u) = R_0 A_1 ... A_{K-1},   A_j = Exp(lambda_j(u) phi_j),   phi_j = Log(R_{j-1}^T R_j),
//
// with the cumulative weights lambda_j of SplineBasis. Writing v_j = lambda_j' phi_j,
// a_j = lambda_j'' phi_j and g_j = lambda_j''' phi_j (primes: time derivatives), the body angular
// velocity omega (R' = R Hat(omega)) and its derivatives follow one factor at a time, from
// omega_(0) = alpha_(0) = jerk_(0) = 0 (thesis eq. 2.38-2.41):
//
//   omega_(j) = A_j^T omega_(j-1) + v_j
//   alpha_(j) = A_j^T alpha_(j-1) + omega_(j) x v_j + a_j
//   jerk_(j)  = A_j^T jerk_(j-1) + 2 alpha_(j) x v_j + omega_(j) x a_j + v_j x (omega_(j) x v_j) +
//   g_j
//
// The jerk line is the time derivative of the alpha line, using d/dt A_j^T = -Hat(v_j) A_j^T and
// phi_j x phi_j = 0. Every quantity is in the body frame of R(u), so omega, alpha and jerk are the
// body angular velocity, acceleration and jerk.
//
// The function is templated on the scalar so that the same code runs on double (So3Spline) and on
// ceres::Jet (CeresSplineHelper), including u itself when the evaluation time depends on an
// unknown time offset.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>

#include "radcal/geometry/so3.hpp"
#include "radcal/spline/spline_basis.hpp"

namespace radcal::spline {

/// Rotation of the body in the world and body-frame angular derivatives at one instant.
template <typename T>
struct So3Kinematics {
  geometry::Matrix3<T> R_wb = geometry::Matrix3<T>::Identity();
  geometry::Vector3<T> omega_b = geometry::Vector3<T>::Zero();  // rad/s
  geometry::Vector3<T> alpha_b = geometry::Vector3<T>::Zero();  // rad/s^2
  geometry::Vector3<T> jerk_b = geometry::Vector3<T>::Zero();   // rad/s^3
};

/// Evaluates one segment. R_first: the segment's first control point (read only if with_rotation).
/// phi[j - 1] = Log(R_{j-1}^T R_j), j = 1 .. K-1. u: normalised time in [0, 1]; inv_dt_s: 1/dt.
/// Derivatives (0..3) selects how many of omega, alpha, jerk are computed; the others stay zero.
template <int K, int Derivatives, typename T>
void EvaluateSo3Segment(const geometry::Matrix3<T>& R_first,
                        const std::array<geometry::Vector3<T>, K - 1>& phi, const T& u,
                        double inv_dt_s, bool with_rotation, So3Kinematics<T>* out) {
  static_assert(Derivatives >= 0 && Derivatives <= 3);
  using Vector3 = geometry::Vector3<T>;
  using Matrix3 = geometry::Matrix3<T>;

  std::array<T, K> lambda, dlambda, ddlambda, dddlambda;
  SplineBasis<K>::template Weights<0, true>(u, inv_dt_s, lambda.data());
  if constexpr (Derivatives >= 1) {
    SplineBasis<K>::template Weights<1, true>(u, inv_dt_s, dlambda.data());
  }
  if constexpr (Derivatives >= 2) {
    SplineBasis<K>::template Weights<2, true>(u, inv_dt_s, ddlambda.data());
  }
  if constexpr (Derivatives >= 3) {
    SplineBasis<K>::template Weights<3, true>(u, inv_dt_s, dddlambda.data());
  }

  Matrix3 R = R_first;
  Vector3 omega = Vector3::Zero();
  Vector3 alpha = Vector3::Zero();
  Vector3 jerk = Vector3::Zero();
  for (int j = 1; j < K; ++j) {
    const Vector3& phi_j = phi[j - 1];
    const Matrix3 A = geometry::ExpSO3<T>(lambda[j] * phi_j);
    if (with_rotation) R = (R * A).eval();
    if constexpr (Derivatives >= 1) {
      const Vector3 v = dlambda[j] * phi_j;
      omega = A.transpose() * omega + v;
      if constexpr (Derivatives >= 2) {
        const Vector3 a = ddlambda[j] * phi_j;
        alpha = A.transpose() * alpha + omega.cross(v) + a;
        if constexpr (Derivatives >= 3) {
          jerk = A.transpose() * jerk + T(2.0) * alpha.cross(v) + omega.cross(a) +
                 v.cross(omega.cross(v)) + dddlambda[j] * phi_j;
        }
      }
    }
  }
  out->R_wb = R;
  out->omega_b = omega;
  out->alpha_b = alpha;
  out->jerk_b = jerk;
}

}  // namespace radcal::spline
