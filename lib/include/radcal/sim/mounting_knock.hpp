// MountingKnock: a sudden change of the radar's mounting in the middle of a simulated recording.
//
// A bumper knock, a loosened bracket or a re-installed radar changes T_cr at one instant while
// the camera keeps its pose: every radar frame measured before the knock sees the motion through
// the initial mounting, every frame measured after it through the knocked one. A system that
// watches a running calibration has to notice that, and its tests need recordings in which it
// happens at a known instant by a known amount. The knock turns the radar about its own origin by
// `rotation_rad` about a random unit axis and shifts it by `translation_m` along a random unit
// direction, both expressed in the camera frame c (left perturbation, as MountingOptions does):
//   R_cr' = Exp(rotation_rad * axis_c) R_cr,    t_cr' = t_cr + translation_m * direction_c,
// so the angle between R_cr and R_cr' is exactly rotation_rad and |t_cr' - t_cr| = translation_m.
// The axis and the direction come from a random stream of their own, so a scenario with a knock
// is bit for bit the scenario without it up to the knock (ScenarioOptions::knock).
#pragma once

#include <Eigen/Core>
#include <string>

#include "radcal/core/time.hpp"
#include "radcal/geometry/se3.hpp"
#include "radcal/sim/random.hpp"

namespace radcal::sim {

struct MountingKnock {
  /// When the knock happens: camera-clock seconds after the scenario start, the origin of
  /// ScenarioOptions::duration_s. Radar frames measured at or after it see the knocked mounting.
  double at_s = 0.0;
  /// Rotation of the radar about its own origin [rad], in [0, pi].
  double rotation_rad = 0.0;
  /// Shift of the radar origin [m], in [0, 1]: the scene keeps 1.5 m or more between the path of
  /// the initial mounting and the nearest wall, so a larger shift could put the radar inside it.
  double translation_m = 0.0;

  /// Checks the amounts and that at_s is finite and > 0; ScenarioOptions::IsValid also checks
  /// that it falls inside the duration.
  bool IsValid(std::string* error) const;
};

/// The mounting after a knock, with what was drawn for it.
struct KnockedMounting {
  /// Camera-clock instant of the knock (start + at_s).
  Timestamp t_camera_clock;
  /// Unit rotation axis and unit translation direction, in the camera frame.
  Eigen::Vector3d axis_c = Eigen::Vector3d::UnitX();
  Eigen::Vector3d direction_c = Eigen::Vector3d::UnitX();
  /// T_cr from t_camera_clock on.
  geometry::SE3<double> T_cr_after;
};

/// Knocks `T_cr` as described above, drawing the axis and then the direction from `rng` (both are
/// drawn whatever the amounts, so the stream does not depend on them). `start` is the camera-clock
/// time of the scenario start.
KnockedMounting DrawMountingKnock(const MountingKnock& knock, const geometry::SE3<double>& T_cr,
                                  Timestamp start, Random& rng);

}  // namespace radcal::sim
