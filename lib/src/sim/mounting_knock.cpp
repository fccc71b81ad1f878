#include "radcal/sim/mounting_knock.hpp"

#include <cmath>
#include <numbers>

#include "radcal/core/result.hpp"
#include "radcal/geometry/so3.hpp"

namespace radcal::sim {

bool MountingKnock::IsValid(std::string* error) const {
  if (!(at_s > 0.0 && std::isfinite(at_s))) return Fail(error, "knock.at_s must be finite and > 0");
  if (!(rotation_rad >= 0.0 && rotation_rad <= std::numbers::pi)) {
    return Fail(error, "knock.rotation_rad must be in [0, pi]");
  }
  if (!(translation_m >= 0.0 && translation_m <= 1.0)) {
    return Fail(error, "knock.translation_m must be in [0, 1]");
  }
  return true;
}

KnockedMounting DrawMountingKnock(const MountingKnock& knock, const geometry::SE3<double>& T_cr,
                                  Timestamp start, Random& rng) {
  KnockedMounting out;
  out.t_camera_clock = start + DurationFromSeconds(knock.at_s);
  out.axis_c = rng.UnitVector();
  out.direction_c = rng.UnitVector();
  out.T_cr_after.R = geometry::ExpSO3<double>(knock.rotation_rad * out.axis_c) * T_cr.R;
  out.T_cr_after.t = T_cr.t + knock.translation_m * out.direction_c;
  return out;
}

}  // namespace radcal::sim
