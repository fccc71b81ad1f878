// Mounting: the true radar-to-camera extrinsic T_cr of a simulated rig.
//
// p_c = R_cr p_r + t_cr (docs/conventions.md): t_cr is the radar origin in the camera frame. The
// nominal mount is a radar beside the camera facing the same way, radar boresight (y_r) along the
// optical axis (z_c), radar right (x_r) along image right (x_c), radar up (z_r) along image up
// (-y_c):
//   R_cr = [1 0 0; 0 0 -1; 0 1 0],   t_cr = (0.08, 0.02, -0.01) m.
// Calibration should not depend on a mount that happens to be axis-aligned, so by default the seed
// tilts it by up to a few degrees and shifts it by a few centimetres. Other kinds cover a
// rear-facing radar (boresight against the optical axis, behind the camera), an arbitrary mount
// (any rotation, a lever arm up to half a metre) and a mount given by the caller.
#pragma once

#include <string>

#include "radcal/geometry/se3.hpp"
#include "radcal/sim/random.hpp"

namespace radcal::sim {

enum class MountingKind {
  kNominal,    // exactly the nominal mount above
  kPerturbed,  // nominal, rotated and shifted at random (default)
  kBackward,   // facing backwards, 15 cm behind the camera, rotated and shifted at random
  kArbitrary,  // uniformly random rotation, translation uniform in a cube
  kGiven,      // MountingOptions::given_T_cr
};

struct MountingOptions {
  MountingKind kind = MountingKind::kPerturbed;
  /// kPerturbed / kBackward: rotation by an angle uniform in [0, max] about a random axis [rad].
  double max_rotation_perturbation_rad = 0.087;  // 5 deg
  /// kPerturbed / kBackward: each translation component shifted uniformly in [-max, max] [m].
  double max_translation_perturbation_m = 0.05;
  /// kArbitrary: each translation component uniform in [-max, max] [m].
  double arbitrary_max_translation_m = 0.5;
  /// kGiven: the extrinsic to use (R must be a rotation).
  geometry::SE3<double> given_T_cr;

  bool IsValid(std::string* error) const;
};

/// The nominal mount described above.
geometry::SE3<double> NominalMounting();

/// T_cr for `options`, drawing what is random from `rng`.
geometry::SE3<double> DrawMounting(const MountingOptions& options, Random& rng);

}  // namespace radcal::sim
