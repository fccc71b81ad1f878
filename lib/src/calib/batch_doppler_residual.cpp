// The Doppler residual of one radar frame: the RadarSpanCostFunction<DopplerResidual>
// instantiation lives here alone.
#include <cmath>
#include <utility>

#include "batch_problem.hpp"
#include "radcal/calib/residual_doppler.hpp"

namespace radcal::calib::batch {

ceres::CostFunction* CreateDopplerCost(const RadarFrame& frame,
                                       const radar::EgoVelocityResult& estimate,
                                       const BatchCalibrationOptions& options,
                                       const spline::CeresSplineHelper<4>& span,
                                       std::size_t* used) {
  DopplerResidual model;
  // The Doppler noise that gated the frame's inliers, the one the pipeline measures.
  model.sigma_mps = options.ego_velocity.doppler_sigma_mps;
  model.cauchy_sigmas = options.doppler_cauchy_sigmas;
  for (std::size_t i = 0; i < frame.points.size(); ++i) {
    const RadarPoint& p = frame.points[i];
    const Eigen::Vector3d xyz(static_cast<double>(p.x_m), static_cast<double>(p.y_m),
                              static_cast<double>(p.z_m));
    const double range = xyz.norm();
    if (options.doppler_use_inliers_only && estimate.inlier_mask[i] == 0) continue;
    if (!xyz.allFinite() || !std::isfinite(p.doppler_mps) || range < 1e-3) continue;
    model.directions.push_back(xyz / range);
    model.doppler_mps.push_back(static_cast<double>(p.doppler_mps));
  }
  *used = model.size();
  // The angle noise of the ego-velocity options; a planar frame has no elevation to be wrong.
  model.CorrectForAngleNoise({0.0, options.ego_velocity.azimuth_sigma_rad,
                              estimate.planar ? 0.0 : options.ego_velocity.elevation_sigma_rad},
                             estimate.v_r_mps);
  if (*used < 4) return nullptr;
  return DopplerResidual::Create(std::move(model), frame.stamp, span);
}

}  // namespace radcal::calib::batch
