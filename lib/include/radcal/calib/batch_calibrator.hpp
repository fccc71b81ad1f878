// CalibrateBatch: the batch radar-camera spatiotemporal calibration from an initial guess
// (thesis chapter 5, Problem 10, eq. 5.41).
//
// Unknowns (eq. 5.40): the control points of an order-4 cumulative B-spline on SO(3) x R^3 for
// the camera trajectory T_wc(t) (camera units), R_cr (an Eigen quaternion on a manifold whose
// tangent is the rotation vector in the camera frame, R_cr <- Exp(d) R_cr), t_cr [m], tau [s],
// bounded to +-window, and s (free, or fixed to 1 for metric egomotion). The radar velocity that
// the spline predicts for a radar frame stamped t is, at camera time t + tau,
//   v_r = R_cr^T (s v_c + omega_c x t_cr),
// with v_c = R_wc^T dp_wc/dt the camera velocity in the camera frame (camera units / s) and
// omega_c the camera's body angular velocity: the radar origin moves with the camera origin plus
// the lever arm, p_wr = s p_wc + R_wc t_cr in metric world units, and v_r is that velocity seen in
// r, R_wr^T = R_cr^T R_wc^T. Residuals:
//   camera   Log(R_meas^T R_wc(t)) / sigma_r and (p_wc(t) - p_meas) / sigma_p per pose, Huber
//            (eq. 5.21-5.22 written for a spline of the camera itself, which the camera's poses
//            alone determine; T_cr enters only through the radar);
//   radar    the ego-velocity residual (eq. 5.31) or the Doppler residual (residual_doppler.hpp);
//   prior    the optional eq. 5.59 (residual_extrinsic_prior.hpp);
//   regulariser  a weak acceleration prior on spline segments holding fewer than two camera poses
//            (camera gaps), so that no control point is left undetermined.
//
// Scale segments (camera_segment.hpp): poses are grouped by StampedPose::segment, and every
// segment gets its own spline (its own knots, starting at its first pose) and its own scale s_k,
// while R_cr, t_cr and tau are shared (metric: every s_k fixed to 1). A radar frame belongs to the
// segment whose spline covers t +- window, and predicts with that segment's trajectory and scale;
// a frame in a gap between segments (or across the boundary of two) is rejected and counted
// (DataCounts::radar_frames_between_segments). A segment too short for a spline (fewer than 8 poses
// or less than 4 knot spacings plus twice the window), or, among several, one that no radar frame
// sees, is dropped and counted, not fatal while another segment is left. One segment is exactly the
// single-scale problem. The guess gives each segment's start through segment_scales (by id), else
// `scale`; the result lists every kept segment's scale (calibration_parameters.hpp).
//
// Pipeline: validate the inputs, estimate each radar frame's ego-velocity, pre-fit the spline to
// the poses (FitPoseSpline; its residuals also give the camera noise when it is not set), build
// and solve the joint problem (Levenberg-Marquardt, sparse normal Cholesky), then gate: the
// solution must be Summary::IsSolutionUsable(), identifiability (identifiability.hpp) is
// computed from the Jacobian at the solution with the trajectory marginalised out (a Schur
// complement), and the covariance of (R_cr, t_cr, tau[, s]) is the inverse of that same marginal
// information. A window that does not identify every parameter is degenerate, never ok.
//
// Failures (status failed, with a message that says what): invalid options; a guess with a
// non-finite or non-rotation value, a scale <= 0 or an offset outside the window; camera poses
// that are too few, not strictly increasing within a segment, in segments that overlap in time or
// resume after another, or (single segment) that span less than 4 knot spacings plus twice the
// window; several segments of which none is long enough; fewer than kMinRadarFrames radar frames
// with an estimate inside the camera's span; a solver that ends without a usable solution.
#pragma once

#include <cstddef>
#include <vector>

#include "radcal/calib/batch_calibration_options.hpp"
#include "radcal/calib/calibration_parameters.hpp"
#include "radcal/calib/calibration_result.hpp"
#include "radcal/core/radar_frame.hpp"
#include "radcal/core/stamped_pose.hpp"

namespace radcal::calib {

/// The least number of usable radar frames in a window.
inline constexpr std::size_t kMinRadarFrames = 20;

/// radar_frames: radar clock, increasing stamps. camera_poses: T_wc on the camera clock, in one or
/// more segments (StampedPose::segment).
CalibrationResult CalibrateBatch(const std::vector<RadarFrame>& radar_frames,
                                 const std::vector<StampedPose>& camera_poses,
                                 const CalibrationParameters& initial_guess,
                                 const BatchCalibrationOptions& options = {});

}  // namespace radcal::calib
