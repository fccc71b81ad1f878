#include "radcal/vo/triangulation.hpp"

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <cmath>

namespace radcal::vo {
namespace {

// Depth below which a point counts as behind or on the camera plane (camera units).
constexpr double kMinDepth = 1e-6;

}  // namespace

std::optional<Eigen::Vector2d> ProjectNormalised(const geometry::SE3<double>& T_cw,
                                                 const Eigen::Vector3d& p_w) {
  const Eigen::Vector3d p_c = T_cw * p_w;
  if (!(p_c.z() > kMinDepth)) return std::nullopt;
  return Eigen::Vector2d(p_c.x() / p_c.z(), p_c.y() / p_c.z());
}

std::optional<TriangulatedPoint> TriangulatePoint(const geometry::SE3<double>& T_aw,
                                                  const Eigen::Vector2d& x_a,
                                                  const geometry::SE3<double>& T_bw,
                                                  const Eigen::Vector2d& x_b,
                                                  const TriangulationGate& gate) {
  const Eigen::Matrix<double, 3, 4> P_a = T_aw.Matrix().topRows<3>();
  const Eigen::Matrix<double, 3, 4> P_b = T_bw.Matrix().topRows<3>();
  Eigen::Matrix4d A;
  A.row(0) = x_a.x() * P_a.row(2) - P_a.row(0);
  A.row(1) = x_a.y() * P_a.row(2) - P_a.row(1);
  A.row(2) = x_b.x() * P_b.row(2) - P_b.row(0);
  A.row(3) = x_b.y() * P_b.row(2) - P_b.row(1);
  const Eigen::JacobiSVD<Eigen::Matrix4d> svd(A, Eigen::ComputeFullV);
  const Eigen::Vector4d h = svd.matrixV().col(3);
  if (!(std::abs(h(3)) > 1e-12 * h.head<3>().norm())) return std::nullopt;  // point at infinity
  TriangulatedPoint out;
  out.p_w = h.head<3>() / h(3);
  if (!out.p_w.allFinite()) return std::nullopt;

  const std::optional<Eigen::Vector2d> reprojected_a = ProjectNormalised(T_aw, out.p_w);
  const std::optional<Eigen::Vector2d> reprojected_b = ProjectNormalised(T_bw, out.p_w);
  if (!reprojected_a || !reprojected_b) return std::nullopt;
  if ((*reprojected_a - x_a).norm() > gate.max_error_normalised ||
      (*reprojected_b - x_b).norm() > gate.max_error_normalised) {
    return std::nullopt;
  }
  // Ray angle at the point, from the two camera centres c = -R^T t.
  const Eigen::Vector3d c_a = -(T_aw.R.transpose() * T_aw.t);
  const Eigen::Vector3d c_b = -(T_bw.R.transpose() * T_bw.t);
  const Eigen::Vector3d ray_a = (out.p_w - c_a).normalized();
  const Eigen::Vector3d ray_b = (out.p_w - c_b).normalized();
  out.parallax_rad = std::atan2(ray_a.cross(ray_b).norm(), ray_a.dot(ray_b));
  if (out.parallax_rad < gate.min_parallax_rad) return std::nullopt;
  return out;
}

}  // namespace radcal::vo
