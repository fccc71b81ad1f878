// CalibrationParameters: the spatiotemporal calibration of a radar to a camera.
//
// Four things relate the radar's measurements to the camera's egomotion (METHOD.md):
//   T_cr   the extrinsic, p_c = R_cr p_r + t_cr (t_cr is the radar origin in the camera frame, m);
//   tau    the time offset, a radar measurement stamped t happened at camera-clock time t + tau;
//   s      the scale of the camera egomotion, metric length = s x camera length (1 when metric).
// The same struct carries an initial guess into the batch solver and the answer out of it.
#pragma once

#include <Eigen/Core>

#include "radcal/geometry/quaternion.hpp"
#include "radcal/geometry/se3.hpp"

namespace radcal::calib {

struct CalibrationParameters {
  geometry::SE3<double> T_cr;
  double time_offset_s = 0.0;
  double scale = 1.0;

  /// Rotation of T_cr as a unit quaternion [w, x, y, z] with w >= 0.
  Eigen::Vector4d QuaternionWxyz() const {
    return geometry::ToWxyz<double>(geometry::QuaternionFromRotationMatrix<double>(T_cr.R));
  }
};

}  // namespace radcal::calib
