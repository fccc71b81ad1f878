// The compressed Doppler block of one frame at a radar velocity, with its Jacobian with respect to
// that velocity: the residual fed through the identity extrinsic with s = 1 and omega = 0, so that
// v_c = v_r. Shared by the tests of the compression and of the angle-noise correction.
#pragma once

#include <ceres/jet.h>

#include <Eigen/Core>
#include <array>
#include <optional>

#include "radcal/calib/residual_doppler.hpp"

namespace radcal::calib::testing {

struct DopplerBlock {
  Eigen::Vector4d y;
  Eigen::Matrix<double, 4, 3> J;
};

/// Nothing when the residual refuses to evaluate.
inline std::optional<DopplerBlock> EvaluateDopplerBlock(const DopplerResidual& model,
                                                        const Eigen::Vector3d& v_r) {
  using Jet = ceres::Jet<double, 3>;
  const std::array<Jet, 4> q = {Jet(0.0), Jet(0.0), Jet(0.0), Jet(1.0)};
  const std::array<Jet, 3> t = {Jet(0.0), Jet(0.0), Jet(0.0)};
  const Jet s(1.0);
  CameraMotion<Jet> motion;
  for (int k = 0; k < 3; ++k) motion.v_c[k] = Jet(v_r[k], k);
  std::array<Jet, 4> residuals;
  if (!model(q.data(), t.data(), &s, motion, residuals.data())) return std::nullopt;
  DopplerBlock block;
  for (int i = 0; i < 4; ++i) {
    block.y[i] = residuals[static_cast<std::size_t>(i)].a;
    block.J.row(i) = residuals[static_cast<std::size_t>(i)].v.transpose();
  }
  return block;
}

}  // namespace radcal::calib::testing
