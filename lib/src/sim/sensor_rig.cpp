#include "radcal/sim/sensor_rig.hpp"

#include <utility>

namespace radcal::sim {

SensorRig::SensorRig(Trajectory trajectory, const geometry::SE3<double>& T_cr, Timestamp start)
    : trajectory_(std::move(trajectory)),
      T_cr_(T_cr),
      T_br_(BodyFromCamera() * T_cr),
      start_(start) {}

geometry::SE3<double> SensorRig::BodyFromCamera() {
  geometry::SE3<double> T_bc;
  T_bc.R << 1.0, 0.0, 0.0,  //
      0.0, 0.0, 1.0,        //
      0.0, -1.0, 0.0;
  return T_bc;
}

void SensorRig::SetMountingKnock(Timestamp t_knock, const geometry::SE3<double>& T_cr_after) {
  t_knock_ = t_knock;
  T_cr_after_ = T_cr_after;
  T_br_after_ = BodyFromCamera() * T_cr_after;
}

KinematicState SensorRig::RigState(Timestamp t_camera_clock) const {
  return trajectory_.Evaluate(SecondsSinceStart(t_camera_clock));
}

KinematicState SensorRig::CameraState(Timestamp t_camera_clock) const {
  return AttachedFrameState(RigState(t_camera_clock), BodyFromCamera());
}

KinematicState SensorRig::RadarState(Timestamp t_camera_clock) const {
  return AttachedFrameState(RigState(t_camera_clock),
                            Knocked(t_camera_clock) ? T_br_after_ : T_br_);
}

}  // namespace radcal::sim
