#include "radcal/sim/kinematic_state.hpp"

#include <Eigen/Geometry>

namespace radcal::sim {

KinematicState AttachedFrameState(const KinematicState& body, const geometry::SE3<double>& T_bx) {
  const Eigen::Matrix3d& R_sb = body.T_sx.R;
  const Eigen::Vector3d& w = body.omega_x_radps;
  const Eigen::Vector3d& t_bx = T_bx.t;
  KinematicState x;
  x.T_sx = body.T_sx * T_bx;
  x.v_s_mps = body.v_s_mps + R_sb * w.cross(t_bx);
  x.a_s_mps2 = body.a_s_mps2 + R_sb * (body.alpha_x_radps2.cross(t_bx) + w.cross(w.cross(t_bx)));
  x.omega_x_radps = T_bx.R.transpose() * w;
  x.alpha_x_radps2 = T_bx.R.transpose() * body.alpha_x_radps2;
  return x;
}

}  // namespace radcal::sim
