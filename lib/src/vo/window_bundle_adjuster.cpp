#include "radcal/vo/window_bundle_adjuster.hpp"

#include <ceres/ceres.h>

#include <Eigen/Geometry>
#include <cassert>
#include <cmath>
#include <unordered_map>
#include <vector>

#include "radcal/vo/triangulation.hpp"

namespace radcal::vo {
namespace {

// Reprojection residual in pixels of one observation.
// Parameters: q_cw (4, Eigen order x y z w), t_cw (3, camera units), p_w (3, camera units).
struct ReprojectionCost {
  ReprojectionCost(const Eigen::Vector2d& x_observed, double focal_px)
      : x_observed_(x_observed), focal_px_(focal_px) {}

  template <typename T>
  bool operator()(const T* q_cw, const T* t_cw, const T* p_w, T* residual) const {
    const Eigen::Map<const Eigen::Quaternion<T>> q(q_cw);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> t(t_cw);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> p(p_w);
    const Eigen::Matrix<T, 3, 1> p_c = q * p + t;
    // A step that moves the point behind the camera is rejected rather than wrapped through
    // infinity.
    if (!(p_c.z() > T(1e-6))) return false;
    residual[0] = T(focal_px_) * (p_c.x() / p_c.z() - T(x_observed_.x()));
    residual[1] = T(focal_px_) * (p_c.y() / p_c.z() - T(x_observed_.y()));
    return true;
  }

  static ceres::CostFunction* Create(const Eigen::Vector2d& x_observed, double focal_px) {
    return new ceres::AutoDiffCostFunction<ReprojectionCost, 2, 4, 3, 3>(
        new ReprojectionCost(x_observed, focal_px));
  }

 private:
  const Eigen::Vector2d x_observed_;
  const double focal_px_;
};

struct PoseBlock {
  Eigen::Quaterniond q_cw;
  Eigen::Vector3d t_cw;
};

}  // namespace

std::optional<WindowBundleAdjustmentSummary> AdjustWindow(
    const WindowBundleAdjustmentOptions& options, VoMap* map) {
  assert(map != nullptr);
  assert(options.focal_px > 0.0 && options.fixed_keyframes >= 1);
  const std::size_t num_keyframes = map->keyframes.size();
  if (num_keyframes < 2) return std::nullopt;

  std::vector<PoseBlock> poses(num_keyframes);
  for (std::size_t k = 0; k < num_keyframes; ++k) {
    poses[k].q_cw = Eigen::Quaterniond(map->keyframes[k].T_cw.R).normalized();
    poses[k].t_cw = map->keyframes[k].T_cw.t;
  }
  // Points observed (in front of the camera) by at least two window keyframes.
  std::unordered_map<TrackId, int> counts;
  for (std::size_t k = 0; k < num_keyframes; ++k) {
    for (const auto& [id, x] : map->keyframes[k].observations) {
      const auto point = map->points.find(id);
      if (point == map->points.end()) continue;
      if (ProjectNormalised(map->keyframes[k].T_cw, point->second.p_w)) ++counts[id];
    }
  }
  std::unordered_map<TrackId, Eigen::Vector3d> points;
  for (const auto& [id, count] : counts) {
    if (count >= 2) points.emplace(id, map->points.at(id).p_w);
  }
  if (points.empty()) return std::nullopt;

  ceres::Problem::Options problem_options;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  ceres::HuberLoss huber(options.huber_px);
  WindowBundleAdjustmentSummary summary;
  for (std::size_t k = 0; k < num_keyframes; ++k) {
    for (const auto& [id, x] : map->keyframes[k].observations) {
      const auto point = points.find(id);
      if (point == points.end()) continue;
      if (!ProjectNormalised(map->keyframes[k].T_cw, point->second)) continue;
      problem.AddResidualBlock(ReprojectionCost::Create(x, options.focal_px), &huber,
                               poses[k].q_cw.coeffs().data(), poses[k].t_cw.data(),
                               point->second.data());
      ++summary.observations;
    }
  }
  for (std::size_t k = 0; k < num_keyframes; ++k) {
    double* q = poses[k].q_cw.coeffs().data();
    if (!problem.HasParameterBlock(q)) continue;
    problem.SetManifold(q, new ceres::EigenQuaternionManifold);
  }
  // Gauge (see the header). Held poses are not written back: the quaternion round trip would
  // change them by round-off.
  std::vector<bool> held(num_keyframes, false);
  std::size_t held_in_problem = 0;
  const auto hold = [&](std::size_t k) {
    held[k] = true;
    if (!problem.HasParameterBlock(poses[k].t_cw.data())) return;
    ++held_in_problem;
    problem.SetParameterBlockConstant(poses[k].q_cw.coeffs().data());
    problem.SetParameterBlockConstant(poses[k].t_cw.data());
  };
  if (num_keyframes == 2) {
    assert(map->keyframes[0].T_cw.t.norm() < 1e-9);
    hold(0);
    if (problem.HasParameterBlock(poses[1].t_cw.data())) {
      problem.SetManifold(poses[1].t_cw.data(), new ceres::SphereManifold<3>);
    }
  } else {
    const std::size_t fixed =
        std::min(static_cast<std::size_t>(options.fixed_keyframes), num_keyframes - 1);
    for (std::size_t k = 0; k < fixed; ++k) hold(k);
    // Held keyframes that share no point with the others hold nothing: the scale would float.
    if (held_in_problem < fixed) return std::nullopt;
  }

  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = ceres::DENSE_SCHUR;
  solver_options.max_num_iterations = options.max_iterations;
  solver_options.num_threads = 1;
  solver_options.logging_type = ceres::SILENT;
  ceres::Solver::Summary ceres_summary;
  ceres::Solve(solver_options, &problem, &ceres_summary);
  if (!ceres_summary.IsSolutionUsable()) return std::nullopt;

  for (std::size_t k = 0; k < num_keyframes; ++k) {
    if (held[k]) continue;
    map->keyframes[k].T_cw.R = poses[k].q_cw.normalized().toRotationMatrix();
    map->keyframes[k].T_cw.t = poses[k].t_cw;
  }
  for (const auto& [id, p_w] : points) map->points[id].p_w = p_w;

  // Outlier observations out; points left with fewer than two observations or behind a camera go.
  const double outlier_sq = options.outlier_px * options.outlier_px;
  std::unordered_map<TrackId, int> kept;
  std::unordered_map<TrackId, bool> behind;
  for (Keyframe& keyframe : map->keyframes) {
    for (auto it = keyframe.observations.begin(); it != keyframe.observations.end();) {
      const auto point = map->points.find(it->first);
      if (point == map->points.end()) {
        ++it;
        continue;
      }
      const std::optional<Eigen::Vector2d> x = ProjectNormalised(keyframe.T_cw, point->second.p_w);
      if (!x) {
        behind[it->first] = true;
        ++it;
        continue;
      }
      if ((options.focal_px * (*x - it->second)).squaredNorm() > outlier_sq) {
        it = keyframe.observations.erase(it);
        ++summary.removed_observations;
        continue;
      }
      ++kept[it->first];
      ++it;
    }
  }
  std::erase_if(map->points, [&](const auto& entry) {
    const bool erase =
        behind.contains(entry.first) || (points.contains(entry.first) && kept[entry.first] < 2);
    if (erase) ++summary.erased_points;
    return erase;
  });
  // RMS over what the adjustment solved for and kept.
  double sum_sq_px = 0.0;
  std::size_t num_kept = 0;
  for (const Keyframe& keyframe : map->keyframes) {
    for (const auto& [id, x_observed] : keyframe.observations) {
      if (!points.contains(id)) continue;
      const auto point = map->points.find(id);
      if (point == map->points.end()) continue;
      const std::optional<Eigen::Vector2d> x = ProjectNormalised(keyframe.T_cw, point->second.p_w);
      if (!x) continue;
      sum_sq_px += (options.focal_px * (*x - x_observed)).squaredNorm();
      ++num_kept;
    }
  }
  summary.rms_px = num_kept > 0 ? std::sqrt(sum_sq_px / static_cast<double>(num_kept)) : 0.0;
  return summary;
}

}  // namespace radcal::vo
