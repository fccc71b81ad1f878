#include "radcal/calib/identifiability.hpp"

#include <Eigen/Eigenvalues>
#include <array>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "radcal/core/result.hpp"

namespace radcal::calib {
namespace {

constexpr std::array<const char*, 3> kAxisNames = {"x", "y", "z"};

std::string ThreeDigits(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.3g", value);
  return buffer;
}

// "camera y" when one axis carries at least 80 % of the direction's energy, else the direction.
std::string AxisPhrase(const Eigen::Vector3d& d, int* dominant_axis) {
  Eigen::Index axis = 0;
  d.cwiseAbs().maxCoeff(&axis);
  *dominant_axis = static_cast<int>(axis);
  if (d[axis] * d[axis] >= 0.8 * d.squaredNorm()) {
    return std::string("camera ") + kAxisNames[static_cast<std::size_t>(axis)];
  }
  *dominant_axis = -1;
  const Eigen::Vector3d u = d.normalized();
  char buffer[96];
  std::snprintf(buffer, sizeof(buffer), "the camera direction (%.2f, %.2f, %.2f)", u.x(), u.y(),
                u.z());
  return buffer;
}

// "camera x or z": the two axes other than `axis`; "axes perpendicular to it" when mixed.
std::string OtherAxes(int axis) {
  if (axis < 0) return "axes perpendicular to it";
  const std::size_t a = static_cast<std::size_t>((axis + 1) % 3);
  const std::size_t b = static_cast<std::size_t>((axis + 2) % 3);
  const std::size_t lo = a < b ? a : b;
  const std::size_t hi = a < b ? b : a;
  return std::string("camera ") + kAxisNames[lo] + " or " + kAxisNames[hi];
}

std::string Describe(const Eigen::VectorXd& w, const std::vector<SegmentScale>& scales,
                     bool identifiable, double stddev_units) {
  const double rotation = w.head<3>().squaredNorm();
  const double translation = w.segment<3>(3).squaredNorm();
  const double tau = w[6] * w[6];
  const Eigen::Index num_scales = w.size() - 7;
  const double scale = num_scales > 0 ? w.tail(num_scales).squaredNorm() : 0.0;
  std::string what;
  std::string action;
  int axis = -1;
  if (translation >= rotation && translation >= tau && translation >= scale) {
    what = "translation along " + AxisPhrase(w.segment<3>(3), &axis);
    action = "rotate about " + OtherAxes(axis);
  } else if (rotation >= tau && rotation >= scale) {
    what = "rotation about " + AxisPhrase(w.head<3>(), &axis);
    action = "translate along " + OtherAxes(axis);
  } else if (tau >= scale) {
    what = "the time offset";
    action = "change speed more often and more sharply (accelerate, brake, shake)";
  } else if (num_scales == 1) {
    what = "the scale";
    action = "translate more, over a longer distance";
  } else {
    Eigen::Index weakest = 0;
    w.tail(num_scales).cwiseAbs().maxCoeff(&weakest);
    what = "the scale of camera segment " +
           std::to_string(scales[static_cast<std::size_t>(weakest)].segment);
    action = "translate more, over a longer distance, while that segment is tracked";
  }
  const std::string spread =
      std::isfinite(stddev_units) ? ThreeDigits(stddev_units) : std::string("unbounded");
  if (identifiable) {
    return "all parameters identified; weakest: " + what + " (stddev " + spread +
           " units of 1 deg / 1 cm / 1 ms / 1 %)";
  }
  return what + " is weakly excited (stddev " + spread +
         " units of 1 deg / 1 cm / 1 ms / 1 %): " + action;
}

}  // namespace

bool IdentifiabilityOptions::IsValid(std::string* error) const {
  if (!(rotation_unit_rad > 0.0))
    return Fail(error, "identifiability.rotation_unit_rad must be > 0");
  if (!(translation_unit_m > 0.0)) {
    return Fail(error, "identifiability.translation_unit_m must be > 0");
  }
  if (!(time_offset_unit_s > 0.0)) {
    return Fail(error, "identifiability.time_offset_unit_s must be > 0");
  }
  if (!(scale_unit_fraction > 0.0)) {
    return Fail(error, "identifiability.scale_unit_fraction must be > 0");
  }
  if (!(min_normalized_information >= 0.0) || !std::isfinite(min_normalized_information)) {
    return Fail(error, "identifiability.min_normalized_information must be finite and >= 0");
  }
  return true;
}

Identifiability AnalyzeIdentifiability(const Eigen::MatrixXd& information, double scale,
                                       const IdentifiabilityOptions& options) {
  assert(information.rows() == 7 || information.rows() == 8);
  std::vector<SegmentScale> scales;
  if (information.rows() == 8) scales.push_back({0, scale});
  return AnalyzeIdentifiability(information, scales, options);
}

std::vector<std::string> ScaleParameterNames(const std::vector<SegmentScale>& scales) {
  if (scales.size() == 1) return {"scale"};
  std::vector<std::string> names;
  names.reserve(scales.size());
  for (const SegmentScale& entry : scales) {
    names.push_back("scale_" + std::to_string(entry.segment));
  }
  return names;
}

Identifiability AnalyzeIdentifiability(const Eigen::MatrixXd& information,
                                       const std::vector<SegmentScale>& scales,
                                       const IdentifiabilityOptions& options) {
  const Eigen::Index n = information.rows();
  assert(n == 7 + static_cast<Eigen::Index>(scales.size()) && information.cols() == n);
  Identifiability out;
  out.parameter_names = {"rot_x", "rot_y", "rot_z", "t_x", "t_y", "t_z", "tau"};
  for (std::string& name : ScaleParameterNames(scales)) {
    out.parameter_names.push_back(std::move(name));
  }

  const double r = options.rotation_unit_rad;
  const double t = options.translation_unit_m;
  std::vector<double> units = {r, r, r, t, t, t, options.time_offset_unit_s};
  for (const SegmentScale& entry : scales) {
    units.push_back(options.scale_unit_fraction * entry.scale);
  }
  Eigen::MatrixXd normalized(n, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < n; ++j) {
      normalized(i, j) = units[static_cast<std::size_t>(i)] * information(i, j) *
                         units[static_cast<std::size_t>(j)];
    }
  }
  normalized = (0.5 * (normalized + normalized.transpose())).eval();

  // Symmetric positive semi-definite: singular values are the eigenvalues (clamped at 0 against
  // round-off), the weakest direction the eigenvector of the smallest.
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(normalized);
  out.singular_values = eig.eigenvalues().reverse().cwiseMax(0.0);
  out.smallest_singular_value = out.singular_values[n - 1];
  out.weakest_direction = eig.eigenvectors().col(0);
  Eigen::Index largest = 0;
  out.weakest_direction.cwiseAbs().maxCoeff(&largest);
  if (out.weakest_direction[largest] < 0.0) out.weakest_direction = -out.weakest_direction;
  out.weakest_stddev_units = out.smallest_singular_value > 0.0
                                 ? 1.0 / std::sqrt(out.smallest_singular_value)
                                 : std::numeric_limits<double>::infinity();
  out.identifiable = std::isfinite(out.smallest_singular_value) &&
                     out.smallest_singular_value >= options.min_normalized_information;
  out.description =
      Describe(out.weakest_direction, scales, out.identifiable, out.weakest_stddev_units);
  return out;
}

}  // namespace radcal::calib
