// CalibrationEstimate: what a calibration says about the mounting of one radar, in the form that
// the online calibration gates, fuses, compares and publishes.
//
// One window of data gives one estimate (EstimateFromReport); the fusion of many windows is an
// estimate too (calibration_fusion.hpp), and so is the factory calibration of a configuration.
// The mounting is (R_cr, t_cr, tau); its uncertainty is a 7 x 7 covariance in the tangent
//   delta = (rot_x, rot_y, rot_z [rad], t_x, t_y, t_z [m], tau [s]),
//   R_cr <- Exp(rot) R_cr (a LEFT perturbation, the rotation vector in the camera frame),
//   t_cr <- t_cr + t,  tau <- tau + tau,
// the order and convention of calib::CalibrationResult::covariance. The difference of two
// estimates in that tangent is Minus(a, b) = (Log(R_a R_b^T), t_a - t_b, tau_a - tau_b).
//
// The scale s of the camera egomotion is carried beside the mounting, never inside it: it belongs
// to the egomotion source (a monocular odometry's scale drifts and restarts), so nothing fuses or
// compares it across windows. With several scale segments in a window the estimate carries the
// latest segment's scale, the one the egomotion source runs on now.
//
// Identified subspace. When the motion of a window cannot show some direction (a car that drives
// on a plane never shows the lever arm along its yaw axis), the batch holds it at the extrinsic
// prior (calib::CalibrationResult::held_directions) and reports the prior's value and variance
// for it: that number is no measurement and must never be fused or compared as one.
// identified_basis is an orthonormal basis (7 x k) of the directions the data did determine: the
// tangent with every held rotation axis and translation direction removed. Information() is the
// information along those directions alone, zero along the held ones.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "radcal/calib/calibration_pipeline.hpp"
#include "radcal/calib/calibration_result.hpp"
#include "radcal/core/result.hpp"
#include "radcal/core/time.hpp"
#include "radcal/geometry/se3.hpp"

namespace radcal::online {

/// Dimension of the mounting tangent (rotation, translation, time offset).
inline constexpr int kTangentSize = 7;
using Tangent = Eigen::Matrix<double, kTangentSize, 1>;
using TangentMatrix = Eigen::Matrix<double, kTangentSize, kTangentSize>;
/// kTangentSize x k, orthonormal columns.
using TangentBasis = Eigen::Matrix<double, kTangentSize, Eigen::Dynamic>;

struct CalibrationEstimate {
  /// p_c = R_cr p_r + t_cr [m].
  geometry::SE3<double> T_cr;
  /// A radar measurement stamped t happened at camera-clock time t + tau [s].
  double time_offset_s = 0.0;
  /// Metric length = scale x camera length; 1 and not estimated for metric egomotion.
  double scale = 1.0;
  bool scale_estimated = false;
  double scale_variance = 0.0;
  /// Covariance of (rot [rad], t [m], tau [s]) in the tangent of the header comment. Along a held
  /// direction: the prior's variance.
  TangentMatrix covariance = TangentMatrix::Identity();
  /// The data the estimate comes from, camera clock (for a fused estimate: the first window's
  /// begin and the last window's end).
  Timestamp window_begin;
  Timestamp window_end;
  /// Orthonormal basis of the identified subspace of the tangent.
  TangentBasis identified_basis = TangentMatrix::Identity();
  /// The directions held at a prior (empty when the data identified everything).
  std::vector<calib::HeldDirection> held_directions;

  /// Number of identified directions (columns of identified_basis).
  int IdentifiedSize() const { return static_cast<int>(identified_basis.cols()); }
  /// B (B^T P B)^-1 B^T for B = identified_basis: the information of the identified directions,
  /// zero along the held ones.
  TangentMatrix Information() const;
  /// B B^T P B B^T: the covariance with the held directions projected out.
  TangentMatrix IdentifiedCovariance() const;
  /// sqrt of the diagonal of IdentifiedCovariance() [rad, m, s].
  Tangent IdentifiedStddev() const;
  /// sqrt of the diagonal of covariance, held directions included [rad, m, s].
  Tangent Stddev() const;
  /// One line for logs: quaternion [w, x, y, z], t_cr, tau, scale, stddevs, window, held
  /// directions.
  std::string Describe() const;
};

/// a minus b in the tangent at b: (Log(R_a R_b^T), t_a - t_b, tau_a - tau_b).
Tangent Minus(const CalibrationEstimate& a, const CalibrationEstimate& b);

/// `estimate` moved by `delta` in its tangent: R_cr <- Exp(rot) R_cr, t_cr += t, tau += tau.
void PlusInPlace(const Tangent& delta, CalibrationEstimate* estimate);

/// An orthonormal basis of the tangent with the held directions removed (rotation axes from the
/// rotation block, translation directions from the translation block). Empty `held`: identity.
TangentBasis IdentifiedBasis(const std::vector<calib::HeldDirection>& held);

/// The held axes of a window come from its motion (the car's direction of travel, its yaw axis)
/// and wander by a few degrees from window to window. Directions of two subspaces closer than this
/// angle count as one: windows that held nearly the same axis share neither the plane orthogonal
/// to it in CommonSubspace (which would leave a single direction of it), nor add a barely
/// determined direction along it in UnionSubspace.
inline constexpr double kSameDirectionDeg = 5.0;

/// An orthonormal basis of the directions in both subspaces spanned by the orthonormal bases `a`
/// and `b` (may have 0 columns): the principal directions of `a` within kSameDirectionDeg of `b`.
TangentBasis CommonSubspace(const TangentBasis& a, const TangentBasis& b);

/// An orthonormal basis of the directions spanned by the orthonormal bases `a` and `b` together;
/// a direction of one within kSameDirectionDeg of the other's span adds nothing.
TangentBasis UnionSubspace(const TangentBasis& a, const TangentBasis& b);

/// The estimate of one window from its calibration report (the window in camera-clock time).
/// Fails with kFailedPrecondition when the report is not ok or has no finite covariance of at
/// least the 7 mounting parameters, and with kInvalidArgument when window_end < window_begin.
/// The gate (acceptance_gate.hpp) decides whether the estimate is good enough to use.
Result<CalibrationEstimate> EstimateFromReport(const calib::CalibrationReport& report,
                                               Timestamp window_begin, Timestamp window_end);

}  // namespace radcal::online
