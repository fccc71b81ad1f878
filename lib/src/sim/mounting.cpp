#include "radcal/sim/mounting.hpp"

#include <Eigen/Geometry>
#include <cassert>
#include <cmath>
#include <numbers>

#include "radcal/core/result.hpp"
#include "radcal/geometry/rotation_matrix_check.hpp"
#include "radcal/geometry/so3.hpp"

namespace radcal::sim {
namespace {

geometry::SE3<double> Perturb(const geometry::SE3<double>& T_cr, const MountingOptions& options,
                              Random& rng) {
  const Eigen::Vector3d axis = rng.UnitVector();
  const double angle = rng.Uniform(0.0, options.max_rotation_perturbation_rad);
  const double m = options.max_translation_perturbation_m;
  Eigen::Vector3d shift;
  for (int i = 0; i < 3; ++i) shift[i] = rng.Uniform(-m, m);
  return {geometry::ExpSO3<double>(angle * axis) * T_cr.R, T_cr.t + shift};
}

}  // namespace

bool MountingOptions::IsValid(std::string* error) const {
  if (!(max_rotation_perturbation_rad >= 0.0 &&
        max_rotation_perturbation_rad <= std::numbers::pi)) {
    return Fail(error, "mounting.max_rotation_perturbation_rad must be in [0, pi]");
  }
  if (!(max_translation_perturbation_m >= 0.0 && std::isfinite(max_translation_perturbation_m))) {
    return Fail(error, "mounting.max_translation_perturbation_m must be finite and >= 0");
  }
  if (!(arbitrary_max_translation_m >= 0.0 && std::isfinite(arbitrary_max_translation_m))) {
    return Fail(error, "mounting.arbitrary_max_translation_m must be finite and >= 0");
  }
  if (kind == MountingKind::kGiven) {
    const Eigen::Matrix3d& R = given_T_cr.R;
    if (!geometry::IsRotationMatrix(R) || !given_T_cr.t.allFinite()) {
      return Fail(error, "mounting.given_T_cr must be finite with a proper rotation matrix");
    }
  }
  return true;
}

geometry::SE3<double> NominalMounting() {
  geometry::SE3<double> T_cr;
  T_cr.R << 1.0, 0.0, 0.0,  //
      0.0, 0.0, -1.0,       //
      0.0, 1.0, 0.0;
  T_cr.t = Eigen::Vector3d(0.08, 0.02, -0.01);
  return T_cr;
}

geometry::SE3<double> DrawMounting(const MountingOptions& options, Random& rng) {
  assert(options.IsValid(nullptr));
  switch (options.kind) {
    case MountingKind::kNominal:
      return NominalMounting();
    case MountingKind::kPerturbed:
      return Perturb(NominalMounting(), options, rng);
    case MountingKind::kBackward: {
      // Turned half a revolution about the radar's up axis: boresight and right both flip.
      geometry::SE3<double> T_cr = NominalMounting();
      T_cr.R =
          T_cr.R * Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      T_cr.t = Eigen::Vector3d(0.0, 0.03, -0.15);
      return Perturb(T_cr, options, rng);
    }
    case MountingKind::kArbitrary: {
      geometry::SE3<double> T_cr;
      T_cr.R = rng.Rotation();
      const double m = options.arbitrary_max_translation_m;
      for (int i = 0; i < 3; ++i) T_cr.t[i] = rng.Uniform(-m, m);
      return T_cr;
    }
    case MountingKind::kGiven:
      return options.given_T_cr;
  }
  return NominalMounting();
}

}  // namespace radcal::sim
