// Projection of a 3x3 matrix onto SO(3).
//
// Linear estimators (closed-form initialisation of R_cr, hand-eye solvers, a rotation accumulated
// through many float products) produce matrices that are only approximately rotations. The
// rotation closest to M in the Frobenius norm is R = U diag(1, 1, d) V^T with M = U S V^T and
// d = det(U V^T) in {+1, -1} (Horn 1988, Umeyama 1991): the sign flip on the smallest singular
// direction keeps det(R) = +1 when M contains a reflection. If M ~= k R for a scalar k, as when
// the closed form in docs/conventions.md estimates A = R_cr / s, then k = trace(R^T M) / 3.
//
// The projection is unique when M has rank >= 2. When the second singular value vanishes
// relative to the largest (rank <= 1, or non-finite input), every rotation about an undetermined
// axis is equally close: that is a numerical failure of the estimator that produced M, reported
// as std::nullopt. For double and float; the SVD is not meant to be differentiated by Jets.
#pragma once

#include <Eigen/Core>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <optional>

#include "radcal/geometry/so3.hpp"

namespace radcal::geometry {

template <typename T>
inline std::optional<Matrix3<T>> ProjectToSO3(const Matrix3<T>& M) {
  // Checked up front: JacobiSVD does not reliably carry a NaN into the singular values.
  if (!M.allFinite()) return std::nullopt;
  const Eigen::JacobiSVD<Matrix3<T>> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Vector3<T>& sigma = svd.singularValues();  // sorted, largest first
  if (sigma(1) <= Eigen::NumTraits<T>::epsilon() * sigma(0)) return std::nullopt;
  const Matrix3<T>& U = svd.matrixU();
  const Matrix3<T>& V = svd.matrixV();
  const Vector3<T> d(T(1), T(1), (U * V.transpose()).determinant() < T(0) ? T(-1) : T(1));
  return Matrix3<T>(U * d.asDiagonal() * V.transpose());
}

}  // namespace radcal::geometry
