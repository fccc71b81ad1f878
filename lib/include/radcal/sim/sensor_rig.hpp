// SensorRig: the moving body with the camera and the radar on it, and the clock that times it.
//
// The rig frame b follows a Trajectory. The camera sits at the rig origin looking forward:
//   R_bc = [1 0 0; 0 0 1; 0 -1 0]  (camera x = rig right, camera z = rig forward, camera y = rig
//   down),
// and the radar sits at T_br = T_bc T_cr, so the radar's pose is T_sr = T_sb T_bc T_cr and the
// camera pose is T_sc = T_sr T_cr^-1 as docs/conventions.md requires. Truth is kept on the camera
// clock: a state asked for at Timestamp t is the state at camera-clock time t, i.e. (t - start)
// seconds into the trajectory. A radar frame stamped t_radar happened at t_radar + tau on this
// clock.
//
// A mounting knock (mounting_knock.hpp) replaces T_cr from one camera-clock instant on: the radar
// state at t >= t_knock is that of T_sb T_bc T_cr_after, while the camera, which the knock does
// not move, keeps its state.
#pragma once

#include <optional>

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
  /// The initial mounting.
  const geometry::SE3<double>& T_cr() const { return T_cr_; }

  /// From camera-clock time t_knock on the radar is mounted at T_cr_after.
  void SetMountingKnock(Timestamp t_knock, const geometry::SE3<double>& T_cr_after);
  /// The mounting in force at camera-clock time t.
  const geometry::SE3<double>& T_cr_at(Timestamp t_camera_clock) const {
    return Knocked(t_camera_clock) ? T_cr_after_ : T_cr_;
  }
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
  bool Knocked(Timestamp t_camera_clock) const { return t_knock_ && t_camera_clock >= *t_knock_; }

  Trajectory trajectory_;
  geometry::SE3<double> T_cr_;
  geometry::SE3<double> T_br_;
  Timestamp start_;
  std::optional<Timestamp> t_knock_;
  geometry::SE3<double> T_cr_after_;
  geometry::SE3<double> T_br_after_;
};

}  // namespace radcal::sim
