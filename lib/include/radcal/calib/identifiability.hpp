// Identifiability: how well one window of data determines (R_cr, t_cr, tau, s), and what to do
// when it does not.
//
// Thesis section 5.5 stacks the per-instant Jacobians of the camera velocity with respect to the
// calibration (eq. 5.55) into a matrix that must have full column rank (eq. 5.56); the minimal
// excitation is rotation about two non-collinear axes and translation along two non-collinear
// directions (eq. 5.58). A batch solve has the exact, finite-sample version of that matrix: the
// information of the calibration parameters after the trajectory has been marginalised out,
//   I = H_cc - H_ck H_kk^-1 H_kc,      H = J^T J of the whitened (and robustified) residuals,
// which is also the inverse of their marginal covariance. Its units differ per parameter, so
// radcal normalises it with a unit per parameter group that has the same practical weight:
//   I_n = S I S,   S = diag(1 deg x3, 1 cm x3, 1 ms, 1 % of s)
// (the rotation tangent is the rotation vector in the camera frame, R_cr <- Exp(d) R_cr). The
// smallest singular value sigma_min of I_n is 1 / (standard deviation)^2 of the worst determined
// combination of the parameters, in those units, and its singular vector is that combination.
// The window is called degenerate when sigma_min < min_normalized_information; the default 1e-3
// means "some combination is not known to better than about 32 units" (32 cm, 32 deg, 32 ms or
// 32 %): far beyond any usable calibration, and far below what a well excited window gives (30 s
// of simulated handheld or agile motion reach 1.5 - 5, i.e. the weakest combination known to
// about 0.5 - 0.8 units), while an exactly unobservable direction (a car that only yaws cannot
// see the lever arm along its yaw axis) gives ~0. A prior (thesis eq. 5.59) adds its own
// information, so a car with the thesis' prior of 10 cm and 30 deg passes the gate with the
// (honest, larger) uncertainty the prior implies.
//
// Limit: the information is that of the estimated trajectory. Camera pose noise makes the
// spline's angular velocity wobble about every axis, and the information counts that wobble as
// excitation: on the simulated car with 1 mrad of pose noise the vertical lever arm looks
// determined to about 7 cm (sigma_min 0.02) although the true motion holds no information on it.
//
// Several scale segments (calibration_parameters.hpp) add one scale per segment, each normalised
// by 1 % of its own value: the information is then (7 + K) x (7 + K) for K estimated scales.
//
// The weakest direction is described for a technician: which parameter group dominates it, along
// or about which camera axis, and the motion that excites it. A lever arm component along camera
// axis a is seen only through omega x t_cr, so it needs rotation about the two other axes; a
// rotation of R_cr about axis a is seen through radar velocities that are not parallel to a, so
// it needs translation across a; tau needs changes of speed (acceleration); the scale needs
// translation.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "radcal/calib/calibration_parameters.hpp"

namespace radcal::calib {

struct IdentifiabilityOptions {
  /// The normalisation units of the header comment.
  double rotation_unit_rad = 0.017453292519943295;  // 1 deg
  double translation_unit_m = 0.01;
  double time_offset_unit_s = 0.001;
  double scale_unit_fraction = 0.01;
  /// Degenerate below this smallest singular value of the normalised information.
  double min_normalized_information = 1e-3;

  bool IsValid(std::string* error) const;
};

struct Identifiability {
  /// Names of the parameters in the order of every vector and matrix here:
  /// rot_x, rot_y, rot_z, t_x, t_y, t_z, tau [, scale | scale_<segment>...].
  std::vector<std::string> parameter_names;
  /// Singular values of the normalised information, descending.
  Eigen::VectorXd singular_values;
  double smallest_singular_value = 0.0;
  /// Unit singular vector of the smallest singular value, in normalised units.
  Eigen::VectorXd weakest_direction;
  /// Standard deviation of the weakest combination in normalised units (1 / sqrt(sigma_min)).
  double weakest_stddev_units = 0.0;
  bool identifiable = false;
  /// What is weak and how to excite it, e.g. "translation along camera y is weakly excited: rotate
  /// about camera x or z".
  std::string description;
};

/// information: marginal information of (rotation vector [rad], t_cr [m], tau [s] and, when
/// information is 8x8, scale), in that order; scale is the estimated s (for its 1 % unit).
Identifiability AnalyzeIdentifiability(const Eigen::MatrixXd& information, double scale,
                                       const IdentifiabilityOptions& options);

/// information: marginal information of (rotation vector [rad], t_cr [m], tau [s], then one
/// scale per entry of `scales`, in that order): (7 + K) x (7 + K) for K = scales.size(), which may
/// be 0 (metric). One scale is named "scale", several "scale_<segment id>".
Identifiability AnalyzeIdentifiability(const Eigen::MatrixXd& information,
                                       const std::vector<SegmentScale>& scales,
                                       const IdentifiabilityOptions& options);

/// The names of the scale parameters of `scales`: {"scale"} for one, {"scale_<segment id>", ...}
/// for several, {} for none.
std::vector<std::string> ScaleParameterNames(const std::vector<SegmentScale>& scales);

}  // namespace radcal::calib
