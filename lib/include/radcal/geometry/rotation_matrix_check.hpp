// IsRotationMatrix: the one test that a 3x3 matrix given from outside (a file, a prior, an
// option) is a proper rotation.
//
// Tolerance: ||R^T R - I||_F <= kRotationMatrixTolerance = 1e-6, and det R > 0. Matrices arrive
// from text (result.json, YAML layouts, configuration priors) printed with 7 to 17 significant
// digits, which leaves R^T R off the identity by up to ~1e-7, and from products of doubles
// (~1e-15). A matrix off by 1e-6 is still a rotation to 1e-6 rad (0.2 arcseconds, far below any
// mounting the calibration can resolve), while a scaled or sheared matrix that a user typed or a
// bug produced misses by far more (a scale of 1 + 1e-6 already gives 3.5e-6).
#pragma once

#include <Eigen/Core>
#include <Eigen/LU>

namespace radcal::geometry {

inline constexpr double kRotationMatrixTolerance = 1e-6;

/// True if `R` is finite, orthonormal to kRotationMatrixTolerance (Frobenius norm of R^T R - I)
/// and has a positive determinant (a rotation, not a reflection).
inline bool IsRotationMatrix(const Eigen::Matrix3d& R) {
  return R.allFinite() &&
         (R.transpose() * R - Eigen::Matrix3d::Identity()).norm() <= kRotationMatrixTolerance &&
         R.determinant() > 0.0;
}

}  // namespace radcal::geometry
