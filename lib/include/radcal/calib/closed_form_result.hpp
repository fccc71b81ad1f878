// ClosedFormResult: what the closed-form initialisation found, how well it fits and what the
// window cannot tell.
//
// The closed form returns a number only when it has one: too few frames, a fit that is a
// reflection or a negative scale come back as an Error from SolveClosedForm, never as a result.
// A returned result always holds R_cr, t_cr, s and tau, and its status says how far to trust them:
//
//   ok                       the residual cost has an interior minimum and every combination of
//                            the parameters is excited above the options' thresholds;
//   time_offset_at_edge      the best tau lies within one grid step of the window's edge: the true
//                            offset may be outside it (widen the window), everything else is
//                            conditional on that tau;
//   degenerate               the motion leaves some combination of the parameters (weakest
//                            below) unobservable or nearly so; the other parameters may still be
//                            good, but the result must not be used without a prior.
// Degenerate takes precedence over time_offset_at_edge; both flags are kept.
//
// Degeneracy is measured twice:
//   - on the linear system in [vec(A); b] (12 unknowns, A = R_cr / s, b = t_cr / s): singular
//     values of its whitened design after scaling the A block by the RMS radar speed and the b
//     block by the RMS camera rate (one factor per block: normalising each column would blow a
//     column that holds only noise up to unit size). A fully excited window has all of them near
//     1 / sqrt(3); a direction the data do not constrain has about noise / speed;
//   - on the constrained model at the solution (thesis eq. 5.55 stacked over the window, eq.
//     5.56), in [rotation (left, in c) | t_cr | s | tau]: its information, with each parameter in
//     units of its degeneracy threshold, has eigenvalues lambda; 1 / sqrt(lambda) is the standard
//     deviation of the combination along the eigenvector, in units of the thresholds. The verdict
//     `degenerate` comes from this one, because the SO(3) constraint restores what the linear
//     system loses (a planar motion leaves a column of A free, not the rotation).
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <string>
#include <vector>

#include "radcal/core/time.hpp"

namespace radcal::calib {

enum class ClosedFormStatus { kOk, kTimeOffsetAtEdge, kDegenerate };

/// "ok", "time_offset_at_edge", "degenerate".
const char* ToString(ClosedFormStatus status);

/// One point of the residual cost over the time offset.
struct ClosedFormCostSample {
  double time_offset_s = 0.0;
  /// Sum over the frames of the Huber loss of the whitened residual of the linear fit at this tau.
  double cost = 0.0;
};

/// Which parameter block a weak direction mostly lies in.
enum class ClosedFormParameter { kRotation, kTranslation, kScale, kTimeOffset };

/// "rotation", "translation", "scale", "time_offset".
const char* ToString(ClosedFormParameter parameter);

struct ClosedFormDegeneracy {
  /// Linear system: singular values of the block-scaled whitened design (see above), ascending,
  /// and the right singular vector of the smallest, in [vec(A) column-major (9); b (3)].
  Eigen::Matrix<double, 12, 1> linear_singular_values = Eigen::Matrix<double, 12, 1>::Zero();
  Eigen::Matrix<double, 12, 1> linear_weakest_direction = Eigen::Matrix<double, 12, 1>::Zero();

  /// Constrained model: number of parameters (8, or 7 with the scale fixed), the standard
  /// deviations along the eigenvectors of the normalised information in units of the thresholds
  /// (descending: the weakest first), and the weakest eigenvector in
  /// [rotation (3) | t_cr (3) | s (1, absent when metric) | tau (1)], in threshold units.
  int num_parameters = 8;
  Eigen::VectorXd normalized_sigmas;
  Eigen::VectorXd weakest_direction;
  /// The block the weakest direction mostly lies in, and its axis in the camera frame (unit,
  /// rotation and translation only; zero otherwise).
  ClosedFormParameter weakest_parameter = ClosedFormParameter::kTranslation;
  Eigen::Vector3d weakest_axis_c = Eigen::Vector3d::Zero();
  /// Marginal standard deviations: rotation about camera x, y, z [rad], t_cr [m], relative scale,
  /// tau [s]; infinite for a parameter the window does not determine.
  Eigen::Vector3d rotation_sigma_rad = Eigen::Vector3d::Zero();
  Eigen::Vector3d translation_sigma_m = Eigen::Vector3d::Zero();
  double relative_scale_sigma = 0.0;
  double time_offset_sigma_s = 0.0;
  /// True when the weakest standard deviation exceeds its threshold.
  bool degenerate = false;
  /// The weakest direction in words a technician can act on.
  std::string description;
};

struct ClosedFormResult {
  ClosedFormStatus status = ClosedFormStatus::kOk;
  /// The extrinsic, p_c = R_cr p_r + t_cr [m], the scale (metric = s x camera length; exactly 1 in
  /// metric mode) and the time offset (a radar stamp t happened at camera time t + tau).
  Eigen::Matrix3d R_cr = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t_cr_m = Eigen::Vector3d::Zero();
  double scale = 1.0;
  double time_offset_s = 0.0;
  bool time_offset_at_window_edge = false;

  /// The unconstrained linear fit at the best tau, A = R_cr / s and b = t_cr / s, and the singular
  /// values of A (descending): their spread says how far the data are from a scaled rotation.
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  Eigen::Vector3d A_singular_values = Eigen::Vector3d::Zero();

  /// Frames given, frames that fall inside the camera trajectory for every tau of the window,
  /// frames of those that the final fit used and rejected as outliers (used + rejected = usable).
  std::size_t frames_total = 0;
  std::size_t frames_usable = 0;
  std::size_t frames_used = 0;
  std::size_t frames_rejected = 0;

  /// Residuals of the final (constrained) model on the used frames, in the radar frame [m/s]:
  /// RMS of the vector norm, its median, and the mean squared whitened residual per degree of
  /// freedom (about 1 when the ego-velocity covariances plus the floor describe the noise).
  double rms_residual_mps = 0.0;
  double median_residual_mps = 0.0;
  double chi2_per_dof = 0.0;
  /// The robust scale of the whitened residuals (their median over the chi^2_3 median, as a
  /// standard deviation factor) that divides them before the Huber and outlier tests.
  double noise_scale = 1.0;

  /// The residual cost over tau: the coarse grid and the refinement's evaluations, by tau.
  std::vector<ClosedFormCostSample> cost_curve;

  ClosedFormDegeneracy degeneracy;
};

}  // namespace radcal::calib
