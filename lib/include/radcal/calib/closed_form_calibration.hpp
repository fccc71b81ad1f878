// SolveClosedForm: R_cr, t_cr, the scale s and the time offset tau from nothing but the data.
//
// The batch calibration (thesis Problem 10, eq. 5.41) is a non-linear least-squares problem: it
// needs a starting point, which the documents do not give and a daemon in the field does not have
// (docs/conventions.md, "Where the documents are wrong or silent"). The camera moves with the
// radar, so at a radar measurement stamped t, which happened at camera time t + tau,
//   s v_c(t + tau) = R_cr v_r(t) - omega_c(t + tau) x t_cr            (rigid-body velocities)
// with v_c, omega_c the camera's velocity (camera units) and body rate in c (CameraVelocity) and
// v_r the radar ego-velocity in r. For a fixed tau this is LINEAR in A = R_cr / s and b = t_cr / s:
//   v_c = A v_r - Hat(omega_c) b                                      (3 equations, 12 unknowns).
//
// Algorithm:
//  1. Usable frames: those whose t + tau lies inside the camera trajectory for every tau of the
//     window, so that every tau is judged on the same frames.
//  2. Linear fit at one tau: weighted least squares on [vec(A); b] with Huber reweighting. The
//     frame weights are isotropic, 1 / (trace(Sigma_v) / 3 + floor^2): propagating Sigma_v through
//     A = R_cr / s gives R Sigma_v R^T / s^2, whose trace does not depend on the unknown rotation,
//     and the common 1 / s^2 changes no minimiser; the full anisotropic covariance enters in step
//     5, where the unknowns are the constrained ones. Residuals are whitened to metric units with
//     the current s and divided by a robust scale (median residual), so the Huber threshold and the
//     cost hold whether or not the reported covariances are right in absolute terms. The cost is
//     the Huber loss times the squared scale, a continuous function of tau comparable across tau.
//  3. tau: the linear fit's cost on a coarse grid over [-window, +window], then a golden-section
//     search in the two grid cells around the best grid point. A minimum within one grid step of
//     the window's edge is flagged: the true offset may lie outside the window.
//  4. Projection: at the best tau, R_cr = the rotation nearest to A (SVD, ProjectToSO3) and
//     1 / s = trace(R_cr^T A) / 3. A well-conditioned A with det(A) < 0 is a reflection no rigid
//     mount produces (poses given as T_cw instead of T_wc, a left-handed frame): an error. A rank-2
//     A (planar motion) still gives the rotation: the projection completes it by the cross product.
//  5. Constrained refinement, alternating two exact sub-problems that both descend the same
//     covariance-weighted cost of the residual r = v_r - R_cr^T (s v_c + omega_c x t_cr):
//       (s, t_cr) given R_cr: linear least squares weighted by (Sigma_v + floor^2 I)^-1, with the
//         noisy v_r as the measurement, so unlike step 2 it is not attenuated by the noise in the
//         regressor (errors in variables shrink A and would inflate s by sigma_v^2 / E|v|^2);
//         in metric mode s = 1 and only t_cr is solved: the constrained variant;
//       R_cr given (s, t_cr): weighted orthogonal Procrustes (Horn, Umeyama) between R_cr v_r and
//         s v_c + omega_c x t_cr, closed form by SVD;
//     with Huber weights on the robustly scaled whitened residuals. Then the frames whose squared
//     scaled residual exceeds the chi^2 outlier threshold are rejected and both sub-problems are
//     solved once more on the others, unweighted by Huber.
//  6. Degeneracy (ClosedFormResult): the linear design's singular values and the information of
//     the constrained model at the solution (thesis eq. 5.55-5.56), with the weakest direction
//     in words.
//
// Errors (a Result, never a number): invalid options; fewer usable frames than min_frames; a
// linear fit that is a reflection or of rank < 2; a non-positive scale.
//
// Cost: linear in the number of frames, one spline query per frame and tau; a 60 s window (1200
// frames) takes a few milliseconds after the camera spline is fitted (tests/calib measure it).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "radcal/calib/camera_velocity.hpp"
#include "radcal/calib/closed_form_options.hpp"
#include "radcal/calib/closed_form_result.hpp"
#include "radcal/core/result.hpp"
#include "radcal/core/time.hpp"

namespace radcal::calib {

/// One radar ego-velocity (EgoVelocityResult with HasEstimate and a 3-D model).
struct ClosedFormRadarSample {
  /// The radar stamp (radar clock).
  Timestamp stamp;
  /// Radar velocity w.r.t. the world, in r [m/s], and its covariance [m^2/s^2].
  Eigen::Vector3d v_r_mps = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance_v_r = Eigen::Matrix3d::Zero();
};

/// See the header comment. Samples need not be sorted; non-finite ones are not usable.
Result<ClosedFormResult> SolveClosedForm(const CameraVelocity& camera,
                                         const std::vector<ClosedFormRadarSample>& radar,
                                         const ClosedFormOptions& options = {});

}  // namespace radcal::calib
