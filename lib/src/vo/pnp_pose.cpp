#include "radcal/vo/pnp_pose.hpp"

#include <cassert>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include "radcal/vo/triangulation.hpp"

namespace radcal::vo {
namespace {

geometry::SE3<double> PoseFromRodrigues(const cv::Mat& rvec, const cv::Mat& tvec) {
  cv::Mat R_cv;
  cv::Rodrigues(rvec, R_cv);
  geometry::SE3<double> T;
  cv::cv2eigen(R_cv, T.R);
  cv::cv2eigen(tvec, T.t);
  return T;
}

}  // namespace

std::optional<PnpPose> EstimatePosePnp(const std::vector<Eigen::Vector3d>& p_w,
                                       const std::vector<Eigen::Vector2d>& x_c,
                                       const PnpOptions& options) {
  assert(p_w.size() == x_c.size());
  assert(options.focal_px > 0.0);
  const std::size_t n = p_w.size();
  if (n < 4) return std::nullopt;
  std::vector<cv::Point3d> object(n);
  std::vector<cv::Point2d> image(n);
  for (std::size_t i = 0; i < n; ++i) {
    object[i] = cv::Point3d(p_w[i].x(), p_w[i].y(), p_w[i].z());
    image[i] = cv::Point2d(options.focal_px * x_c[i].x(), options.focal_px * x_c[i].y());
  }
  const cv::Matx33d K(options.focal_px, 0.0, 0.0, 0.0, options.focal_px, 0.0, 0.0, 0.0, 1.0);
  cv::Mat rvec;
  cv::Mat tvec;
  std::vector<int> ransac_inliers;
  const bool found =
      cv::solvePnPRansac(object, image, K, cv::noArray(), rvec, tvec, false,
                         options.ransac_iterations, static_cast<float>(options.threshold_px),
                         options.confidence, ransac_inliers, cv::SOLVEPNP_AP3P);
  if (!found || ransac_inliers.size() < 4) return std::nullopt;

  std::vector<cv::Point3d> object_in;
  std::vector<cv::Point2d> image_in;
  for (const int i : ransac_inliers) {
    object_in.push_back(object[static_cast<std::size_t>(i)]);
    image_in.push_back(image[static_cast<std::size_t>(i)]);
  }
  cv::solvePnPRefineLM(object_in, image_in, K, cv::noArray(), rvec, tvec);

  PnpPose out;
  out.T_cw = PoseFromRodrigues(rvec, tvec);
  if (!out.T_cw.R.allFinite() || !out.T_cw.t.allFinite()) return std::nullopt;
  // Re-select the inliers with the refined pose: RANSAC's set was chosen with a minimal-sample
  // pose and may miss points that the refined one explains.
  double sum_sq_px = 0.0;
  const double threshold_sq = options.threshold_px * options.threshold_px;
  for (std::size_t i = 0; i < n; ++i) {
    const std::optional<Eigen::Vector2d> x = ProjectNormalised(out.T_cw, p_w[i]);
    if (!x) continue;
    const double error_sq = (options.focal_px * (*x - x_c[i])).squaredNorm();
    if (error_sq > threshold_sq) continue;
    out.inliers.push_back(static_cast<int>(i));
    sum_sq_px += error_sq;
  }
  if (out.inliers.empty()) return std::nullopt;
  out.rms_px = std::sqrt(sum_sq_px / static_cast<double>(out.inliers.size()));
  return out;
}

}  // namespace radcal::vo
