// CameraVelocity: the camera's own linear and angular velocity, in the camera frame, from its
// egomotion T_wc.
//
// The closed-form initialisation (docs/conventions.md) compares, frame by frame, the radar
// ego-velocity v_r with the camera velocity at the same instant, v_c = R_wc^T dp_wc/dt (camera
// units / s, in c), and the camera's body angular velocity omega_c (dR_wc/dt = R_wc Hat(omega_c),
// rad/s, in c). A tracker reports poses, not velocities, at instants that are not the radar's, so
// the poses are differentiated through a fitted trajectory, queried at arbitrary camera-clock
// times.
//
// The trajectory is the SO(3) + R^3 B-spline of order 4 that FitPoseSpline fits (thesis 2.1.5),
// not a local polynomial around each query:
//   - the batch refinement starts from the same fit, so the initialisation sees the velocities the
//     refinement will see, and the fit is paid for once;
//   - its derivatives are analytic and continuous (C^2), at any time, with no window to choose per
//     query and no edge effects except at the ends of the data;
//   - the knot spacing is the one smoothing knob: poses are a noisy function of time and their
//     derivatives amplify that noise, so wider knots trade a smaller velocity noise against the
//     bias of not following fast motion (tests/calib measure both on the simulator).
// Besides v_c and omega_c a query returns their time derivatives, dv_c/dt (in c: -omega_c x v_c +
// R_wc^T d^2p_wc/dt^2) and alpha_c, which the time offset's Jacobian needs (thesis eq. 5.55).
//
// World frame, scale: nothing is assumed about w (docs/conventions.md) and the velocities do not
// depend on it; v_c is in the units of the poses, metric v_c = s x v_c.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "radcal/core/result.hpp"
#include "radcal/core/stamped_pose.hpp"
#include "radcal/core/time.hpp"
#include "radcal/spline/pose_spline_fit.hpp"

namespace radcal::calib {

/// The camera's motion at one camera-clock instant, all vectors in the camera frame c.
struct CameraVelocitySample {
  /// Linear velocity of the camera w.r.t. the world [camera units / s].
  Eigen::Vector3d v_c = Eigen::Vector3d::Zero();
  /// Angular velocity (body rate) [rad/s].
  Eigen::Vector3d omega_c_radps = Eigen::Vector3d::Zero();
  /// d v_c / dt, the time derivative of the vector v_c as expressed in c [camera units / s^2].
  Eigen::Vector3d dv_c_dt = Eigen::Vector3d::Zero();
  /// d omega_c / dt [rad/s^2].
  Eigen::Vector3d alpha_c_radps2 = Eigen::Vector3d::Zero();
};

class CameraVelocity {
 public:
  /// Fits the pose spline to T_wc poses (strictly increasing camera-clock stamps) and keeps it.
  /// Errors are those of FitPoseSpline (too few poses, unordered stamps, invalid options, ...).
  static Result<CameraVelocity> Fit(const std::vector<StampedPose>& T_wc,
                                    const spline::PoseSplineFitOptions& options = {});

  /// From a spline that has already been fitted to T_wc.
  explicit CameraVelocity(spline::PoseSplineFit<4> fit);

  /// The half-open domain [begin, end) of camera-clock times that can be queried.
  Timestamp begin() const { return fit_.rotation.t0(); }
  Timestamp end() const { return fit_.rotation.end_time(); }
  bool Contains(Timestamp t_camera_clock) const { return fit_.rotation.Contains(t_camera_clock); }

  /// The camera's motion at t, nullopt outside [begin, end).
  std::optional<CameraVelocitySample> Evaluate(Timestamp t_camera_clock) const;

  const spline::PoseSplineFit<4>& fit() const { return fit_; }

 private:
  spline::PoseSplineFit<4> fit_;
};

}  // namespace radcal::calib
