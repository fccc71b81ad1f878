#include "radcal/vo/two_view_initializer.hpp"

#include <algorithm>
#include <cassert>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <utility>

#include "radcal/core/median.hpp"
#include "radcal/vo/triangulation.hpp"
#include "radcal/vo/vo_map.hpp"
#include "radcal/vo/window_bundle_adjuster.hpp"

namespace radcal::vo {
namespace {

// The five-point solver needs five correspondences; RANSAC needs a few more to be meaningful.
constexpr std::size_t kMinCorrespondences = 8;
// Two views and a good start: Levenberg-Marquardt converges in a handful of iterations.
constexpr int kRefineIterations = 15;

std::optional<TwoViewGeometry> Fail(TwoViewFailure reason, TwoViewFailure* failure) {
  if (failure) *failure = reason;
  return std::nullopt;
}

}  // namespace

std::optional<TwoViewGeometry> InitialiseTwoView(const std::vector<Eigen::Vector2d>& x_0,
                                                 const std::vector<Eigen::Vector2d>& x_1,
                                                 const TwoViewOptions& options,
                                                 TwoViewFailure* failure) {
  assert(x_0.size() == x_1.size());
  assert(options.focal_px > 0.0);
  if (failure) *failure = TwoViewFailure::kNone;
  const std::size_t n = x_0.size();
  if (n < kMinCorrespondences || n < static_cast<std::size_t>(options.min_points)) {
    return Fail(TwoViewFailure::kTooFewCorrespondences, failure);
  }
  // Ideal pixels with the principal point at 0: the thresholds stay in pixels.
  std::vector<cv::Point2d> u_0(n);
  std::vector<cv::Point2d> u_1(n);
  for (std::size_t i = 0; i < n; ++i) {
    u_0[i] = cv::Point2d(options.focal_px * x_0[i].x(), options.focal_px * x_0[i].y());
    u_1[i] = cv::Point2d(options.focal_px * x_1[i].x(), options.focal_px * x_1[i].y());
  }
  const cv::Matx33d K(options.focal_px, 0.0, 0.0, 0.0, options.focal_px, 0.0, 0.0, 0.0, 1.0);
  cv::Mat mask;
  const cv::Mat E = cv::findEssentialMat(u_0, u_1, K, cv::RANSAC, options.essential_confidence,
                                         options.essential_threshold_px, mask);
  // findEssentialMat may stack several solutions (3 x 3k); any but exactly one is a failure here.
  if (E.rows != 3 || E.cols != 3) return Fail(TwoViewFailure::kEssentialFailed, failure);
  cv::Mat R_cv;
  cv::Mat t_cv;
  const int in_front = cv::recoverPose(E, u_0, u_1, K, R_cv, t_cv, mask);
  if (in_front < options.min_points) return Fail(TwoViewFailure::kEssentialFailed, failure);

  Eigen::Matrix3d R_10;
  Eigen::Vector3d t_10;
  cv::cv2eigen(R_cv, R_10);
  cv::cv2eigen(t_cv, t_10);

  // The RANSAC model comes from a minimal sample; a two-view bundle adjustment over its inliers
  // turns it into the maximum-likelihood pose (and keeps |t| = 1).
  VoMap map;
  map.keyframes.resize(2);
  map.keyframes[1].T_cw = geometry::SE3<double>{R_10, t_10.normalized()};
  const TriangulationGate loose_gate{0.0, 4.0 * options.essential_threshold_px / options.focal_px};
  for (std::size_t i = 0; i < n; ++i) {
    if (mask.at<unsigned char>(static_cast<int>(i)) == 0) continue;
    const std::optional<TriangulatedPoint> point =
        TriangulatePoint(map.keyframes[0].T_cw, x_0[i], map.keyframes[1].T_cw, x_1[i], loose_gate);
    if (!point) continue;
    map.points[i].p_w = point->p_w;
    map.keyframes[0].observations[i] = x_0[i];
    map.keyframes[1].observations[i] = x_1[i];
  }
  WindowBundleAdjustmentOptions refine;
  refine.focal_px = options.focal_px;
  refine.max_iterations = kRefineIterations;
  refine.huber_px = options.essential_threshold_px;
  refine.outlier_px = options.max_point_error_px;
  if (!AdjustWindow(refine, &map)) return Fail(TwoViewFailure::kEssentialFailed, failure);

  TwoViewGeometry out;
  out.T_10 = map.keyframes[1].T_cw;
  out.p_0.assign(n, std::nullopt);
  const TriangulationGate gate{options.min_point_parallax_rad,
                               options.max_point_error_px / options.focal_px};
  std::vector<double> parallax;
  parallax.reserve(n);
  for (const auto& [i, point] : map.points) {
    const std::optional<TriangulatedPoint> refined =
        TriangulatePoint(map.keyframes[0].T_cw, x_0[i], out.T_10, x_1[i], gate);
    if (!refined) continue;
    out.p_0[i] = refined->p_w;
    parallax.push_back(refined->parallax_rad);
  }
  out.num_points = parallax.size();
  if (out.num_points < static_cast<std::size_t>(options.min_points)) {
    return Fail(TwoViewFailure::kLowParallax, failure);
  }
  out.median_parallax_rad = Median(std::move(parallax));
  if (out.median_parallax_rad < options.min_median_parallax_rad) {
    return Fail(TwoViewFailure::kLowParallax, failure);
  }
  return out;
}

}  // namespace radcal::vo
