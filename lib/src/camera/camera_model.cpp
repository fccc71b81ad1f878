#include "radcal/camera/camera_model.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

#include "radcal/core/result.hpp"

namespace radcal::camera {
namespace {

// Newton stops once the re-distorted point is this close to the input in normalised units; with
// focal lengths below 1e4 px that is below 1e-9 px, far under any feature detector's noise.
constexpr double kResidualTolerance = 1e-13;
constexpr int kMaxNewtonIterations = 30;
// Halvings of a Newton step that increased the residual before the pixel is given up.
constexpr int kMaxStepHalvings = 20;

struct RadTan {
  double k1 = 0.0, k2 = 0.0, p1 = 0.0, p2 = 0.0, k3 = 0.0;

  explicit RadTan(const std::vector<double>& c)
      : k1(c[0]), k2(c[1]), p1(c[2]), p2(c[3]), k3(c.size() > 4 ? c[4] : 0.0) {}

  Eigen::Vector2d Distort(const Eigen::Vector2d& p, Eigen::Matrix2d* jacobian) const {
    const double x = p.x();
    const double y = p.y();
    const double r2 = x * x + y * y;
    const double g = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
    const Eigen::Vector2d d(g * x + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x),
                            g * y + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y);
    if (jacobian != nullptr) {
      const double dg_dr2 = k1 + r2 * (2.0 * k2 + 3.0 * r2 * k3);
      (*jacobian)(0, 0) = g + 2.0 * x * x * dg_dr2 + 2.0 * p1 * y + 6.0 * p2 * x;
      (*jacobian)(0, 1) = 2.0 * x * y * dg_dr2 + 2.0 * p1 * x + 2.0 * p2 * y;
      (*jacobian)(1, 0) = 2.0 * x * y * dg_dr2 + 2.0 * p1 * x + 2.0 * p2 * y;
      (*jacobian)(1, 1) = g + 2.0 * y * y * dg_dr2 + 6.0 * p1 * y + 2.0 * p2 * x;
    }
    return d;
  }
};

struct Equidistant {
  double k1 = 0.0, k2 = 0.0, k3 = 0.0, k4 = 0.0;

  explicit Equidistant(const std::vector<double>& c) : k1(c[0]), k2(c[1]), k3(c[2]), k4(c[3]) {}

  double ThetaD(double theta) const {
    const double t2 = theta * theta;
    return theta * (1.0 + t2 * (k1 + t2 * (k2 + t2 * (k3 + t2 * k4))));
  }
  double DThetaD(double theta) const {
    const double t2 = theta * theta;
    return 1.0 + t2 * (3.0 * k1 + t2 * (5.0 * k2 + t2 * (7.0 * k3 + t2 * 9.0 * k4)));
  }
};

// Damped Newton on D(x) = x_d for the radial-tangential model.
std::optional<Eigen::Vector2d> UndistortRadTan(const RadTan& model, const Eigen::Vector2d& x_d) {
  Eigen::Vector2d x = x_d;
  Eigen::Matrix2d jacobian;
  Eigen::Vector2d residual = model.Distort(x, &jacobian) - x_d;
  for (int iteration = 0; iteration < kMaxNewtonIterations; ++iteration) {
    if (residual.norm() < kResidualTolerance) {
      // A fold (det <= 0) means the preimage is not unique: refuse it.
      if (jacobian.determinant() <= 0.0) return std::nullopt;
      return x;
    }
    const double det = jacobian.determinant();
    if (!(std::abs(det) > 1e-12)) return std::nullopt;
    const Eigen::Vector2d step = jacobian.inverse() * residual;
    double scale = 1.0;
    bool improved = false;
    for (int halving = 0; halving < kMaxStepHalvings; ++halving, scale *= 0.5) {
      const Eigen::Vector2d candidate = x - scale * step;
      Eigen::Matrix2d candidate_jacobian;
      const Eigen::Vector2d candidate_residual =
          model.Distort(candidate, &candidate_jacobian) - x_d;
      if (candidate_residual.norm() < residual.norm()) {
        x = candidate;
        residual = candidate_residual;
        jacobian = candidate_jacobian;
        improved = true;
        break;
      }
    }
    if (!improved) return std::nullopt;
  }
  if (residual.norm() < kResidualTolerance && jacobian.determinant() > 0.0) return x;
  return std::nullopt;
}

// Newton on theta_d(theta) = |x_d|; returns theta in [0, pi/2).
std::optional<double> SolveTheta(const Equidistant& model, double theta_d) {
  constexpr double kHalfPi = 1.5707963267948966;
  double theta = std::min(theta_d, kHalfPi - 1e-6);
  for (int iteration = 0; iteration < kMaxNewtonIterations; ++iteration) {
    const double residual = model.ThetaD(theta) - theta_d;
    const double slope = model.DThetaD(theta);
    if (std::abs(residual) < kResidualTolerance) {
      if (slope <= 0.0 || theta >= kHalfPi) return std::nullopt;
      return theta;
    }
    if (!(slope > 0.0)) return std::nullopt;
    theta -= residual / slope;
    if (!(theta >= 0.0) || theta >= kHalfPi) return std::nullopt;
  }
  return std::nullopt;
}

}  // namespace

const char* ToString(DistortionModel model) {
  switch (model) {
    case DistortionModel::kNone:
      return "none";
    case DistortionModel::kRadialTangential:
      return "radtan";
    case DistortionModel::kEquidistant:
      return "equidistant";
  }
  return "unknown";
}

bool CameraModel::IsValid(std::string* error) const {
  if (width_px <= 0 || height_px <= 0) {
    return Fail(error, "image size must be positive, got " + std::to_string(width_px) + " x " +
                           std::to_string(height_px) + " px");
  }
  if (!(std::isfinite(fx_px) && fx_px > 0.0 && std::isfinite(fy_px) && fy_px > 0.0)) {
    return Fail(error, "focal lengths must be positive and finite, got fx " +
                           std::to_string(fx_px) + ", fy " + std::to_string(fy_px) + " px");
  }
  if (!(std::isfinite(cx_px) && std::isfinite(cy_px))) {
    return Fail(error, "principal point must be finite");
  }
  const std::size_t count = distortion_coefficients.size();
  switch (distortion) {
    case DistortionModel::kNone:
      if (count != 0) {
        return Fail(error,
                    "distortion model none takes no coefficients, got " + std::to_string(count));
      }
      break;
    case DistortionModel::kRadialTangential:
      if (count != 4 && count != 5) {
        return Fail(error, "radtan distortion takes 4 or 5 coefficients (k1 k2 p1 p2 [k3]), got " +
                               std::to_string(count));
      }
      break;
    case DistortionModel::kEquidistant:
      if (count != 4) {
        return Fail(error, "equidistant distortion takes 4 coefficients (k1 k2 k3 k4), got " +
                               std::to_string(count));
      }
      break;
  }
  for (double c : distortion_coefficients) {
    if (!std::isfinite(c)) return Fail(error, "distortion coefficients must be finite");
  }
  return true;
}

cv::Matx33d CameraModel::CameraMatrix() const {
  return cv::Matx33d(fx_px, 0.0, cx_px, 0.0, fy_px, cy_px, 0.0, 0.0, 1.0);
}

Eigen::Vector2d CameraModel::Distort(const Eigen::Vector2d& x) const {
  switch (distortion) {
    case DistortionModel::kNone:
      return x;
    case DistortionModel::kRadialTangential:
      return RadTan(distortion_coefficients).Distort(x, nullptr);
    case DistortionModel::kEquidistant: {
      const double r = x.norm();
      // theta_d / r -> 1 as r -> 0 (theta = atan(r) ~ r); below 1e-12 the ratio is 1 to round-off.
      if (r < 1e-12) return x;
      const double theta_d = Equidistant(distortion_coefficients).ThetaD(std::atan(r));
      return (theta_d / r) * x;
    }
  }
  return x;
}

std::optional<Eigen::Vector2d> CameraModel::Project(const Eigen::Vector3d& p_c) const {
  assert(IsValid(nullptr));
  if (!(p_c.z() > 0.0)) return std::nullopt;
  const Eigen::Vector2d x_d = Distort(p_c.head<2>() / p_c.z());
  return Eigen::Vector2d(fx_px * x_d.x() + cx_px, fy_px * x_d.y() + cy_px);
}

std::optional<Eigen::Vector2d> CameraModel::Undistort(const Eigen::Vector2d& pixel) const {
  assert(IsValid(nullptr));
  const Eigen::Vector2d x_d((pixel.x() - cx_px) / fx_px, (pixel.y() - cy_px) / fy_px);
  switch (distortion) {
    case DistortionModel::kNone:
      return x_d;
    case DistortionModel::kRadialTangential:
      return UndistortRadTan(RadTan(distortion_coefficients), x_d);
    case DistortionModel::kEquidistant: {
      const double theta_d = x_d.norm();
      if (theta_d < 1e-12) return x_d;
      const std::optional<double> theta = SolveTheta(Equidistant(distortion_coefficients), theta_d);
      if (!theta) return std::nullopt;
      return (std::tan(*theta) / theta_d) * x_d;
    }
  }
  return std::nullopt;
}

void CameraModel::UndistortPoints(const std::vector<cv::Point2f>& pixels,
                                  std::vector<cv::Point2f>* normalised) const {
  assert(normalised != nullptr);
  normalised->resize(pixels.size());
  constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
  for (std::size_t i = 0; i < pixels.size(); ++i) {
    const std::optional<Eigen::Vector2d> x = Undistort(Eigen::Vector2d(pixels[i].x, pixels[i].y));
    (*normalised)[i] = x ? cv::Point2f(static_cast<float>(x->x()), static_cast<float>(x->y()))
                         : cv::Point2f(kNaN, kNaN);
  }
}

std::optional<Eigen::Vector3d> CameraModel::Bearing(const Eigen::Vector2d& pixel) const {
  const std::optional<Eigen::Vector2d> x = Undistort(pixel);
  if (!x) return std::nullopt;
  return Eigen::Vector3d(x->x(), x->y(), 1.0).normalized();
}

}  // namespace radcal::camera
