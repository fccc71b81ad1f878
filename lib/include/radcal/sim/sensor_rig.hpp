// SensorRig: the moving body with the camera and the radar on it, and the clock that times it.
//
// The rig frame b follows a Trajectory. The camera sits at the rig origin looking forward:
//   R_bc = [1 0 0; 0 0 1; 0 -1 0]  (camera x = rig right, camera z = rig forward, camera y = rig
//   down),
// and the radar sits at T_br = T_bc T_cr, so the radar's pose is T_sr = T_sb T_bc T_cr and the
// camera pose is T_sc = T_sr T_cr^-1 as METHOD.md requires. Truth is kept on the camera clock: a
// state asked for at Timestamp t is the state at camera-clock time t, i.e. (t - start) seconds into
// the trajectory. A radar frame stamped t_radar happened at t_radar + tau on this clock.
#pragma once

#include "radcal/core/time.hpp"
#include "radcal/geometry/se3.hpp"
#include "radcal/sim/kinematic_state.hpp"
#include "radcal/sim/trajectory.hpp"

namespace radcal::sim {

class SensorRig {
 public:
  SensorRig(Trajectory trajectory, const geometry::SE3<double>& T_cr, Timestamp start);

  /// The fixed camera mount in the rig, T_bc.
  static geometry::SE3<double> BodyFromCamera();

  const Trajectory& trajectory() const { return trajectory_; }
  const geometry::SE3<double>& T_cr() const { return T_cr_; }
  Timestamp start() const { return start_; }

  /// Seconds from the start to camera-clock time t (exact for |t - start| < 2^53 ns).
  double SecondsSinceStart(Timestamp t_camera_clock) const {
    return ToSeconds(t_camera_clock - start_);
  }

  KinematicState RigState(Timestamp t_camera_clock) const;
  KinematicState CameraState(Timestamp t_camera_clock) const;
  /// Radar state; VelocityInBody() is the radar ego-velocity v_r, omega_x_radps its angular
  /// velocity.
  KinematicState RadarState(Timestamp t_camera_clock) const;

 private:
  Trajectory trajectory_;
  geometry::SE3<double> T_cr_;
  geometry::SE3<double> T_br_;
  Timestamp start_;
};

}  // namespace radcal::sim
