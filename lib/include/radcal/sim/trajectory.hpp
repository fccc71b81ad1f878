// Trajectory: a smooth, analytic ground-truth motion of the sensor rig, with exact derivatives.
//
// The rig frame b is the body that carries both sensors: x right, y forward, z up (the radar's axis
// convention). The camera sits at the rig origin looking along y (SensorRig), the radar wherever
// the mounting puts it. Every profile is a closed form in time, so velocity, acceleration, angular
// velocity and angular acceleration are exact (KinematicState), and the radar ego-velocity the
// Doppler encodes is known to round-off.
//
// Handheld and agile (thesis 5.6.1, Fig. 5.5): about a rest pose {R_rest = Rz(heading), center},
//   p_s(t) = center + R_rest d(t),   R_sb(t) = R_rest Rz(yaw(t)) Rx(pitch(t)) Ry(roll(t)),
// where each of the six channels d_x, d_y, d_z, yaw, pitch, roll is a sum of two sinusoids
// A_k sin(w_k t + phi_k) with a random phase, amplitude and frequency drawn within the profile's
// ranges. Yaw turns about up, pitch about right, roll about forward (the optical axis), which is
// why roll may be large without the camera losing sight of a checkerboard in front of it. The body
// rates follow the chain rule of the elementary rotations exactly (see trajectory.cpp).
//   handheld  high linear / low rotational velocity (Fig. 5.5a): over 60 s the median linear speed
//             of the radar is 0.6-1.4 m/s and its median angular speed 8-20 deg/s, depending on the
//             seed.
//   agile     low linear / high rotational velocity (Fig. 5.5b): median linear speed 0.35-0.8 m/s
//             (always below the handheld speed of the same seed), median angular speed 50-100
//             deg/s. The thesis reports that this trajectory calibrates rotation and scale about as
//             well as the handheld one and translation and tau much better; a slower agile motion
//             (0.12-0.35 m/s, tried first) reversed that for rotation and tau, since the radar's
//             velocity direction, which carries the rotation, is then drowned in its noise.
// Both rotate about three axes and translate along three directions: the excitation that thesis
// eq. 5.58 requires.
//
// Vehicle: a planar figure-eight (lemniscate of Gerono) at car speeds, x = A sin(th), y = (B/2)
// sin(2 th), th = w t + phi, with the rig's forward axis along the velocity (no side slip), so the
// only rotation is yaw and the height is constant: linear speed always within 2.2-7.8 m/s, yaw
// rate below 45 deg/s. This motion is nearly degenerate for calibration (thesis 5.5.2), as a real
// car is.
#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>
#include <string_view>

#include "radcal/geometry/se3.hpp"
#include "radcal/sim/kinematic_state.hpp"
#include "radcal/sim/random.hpp"

namespace radcal::sim {

enum class TrajectoryProfile { kHandheld, kAgile, kVehicle };

/// "handheld", "agile", "vehicle".
const char* ToString(TrajectoryProfile profile);
std::optional<TrajectoryProfile> TrajectoryProfileFromString(std::string_view name);

struct TrajectoryOptions {
  TrajectoryProfile profile = TrajectoryProfile::kHandheld;
  /// Rest position of the rig in the scene frame [m]; for the vehicle the centre of the
  /// figure-eight, whose z is the constant rig height.
  Eigen::Vector3d center_s_m = Eigen::Vector3d(0.0, 0.0, 1.3);
  /// Heading of the rig's forward axis at rest, about scene z, from scene +y [rad]. For the
  /// vehicle, the orientation of the figure-eight's long axis (from scene +x).
  double heading_rad = 0.0;

  bool IsValid(std::string* error) const;
};

/// One term A sin(w t + phi) of a channel.
struct SinusoidTerm {
  double amplitude = 0.0;
  double angular_frequency_radps = 0.0;
  double phase_rad = 0.0;
};

/// A scalar signal x(t) = sum_k A_k sin(w_k t + phi_k) and its exact derivatives.
struct SinusoidChannel {
  std::array<SinusoidTerm, 2> terms{};

  /// d^order x / dt^order, order in [0, 2].
  double Derivative(double t_s, int order) const;
};

class Trajectory {
 public:
  /// Draws the profile's random parameters from `rng`.
  static Trajectory Generate(const TrajectoryOptions& options, Random& rng);

  /// State of the rig frame b at t_s seconds after the scenario start (any real t_s).
  KinematicState Evaluate(double t_s) const;

  TrajectoryProfile profile() const { return options_.profile; }
  const TrajectoryOptions& options() const { return options_; }

  /// The pose about which the rig oscillates (all channels zero). For the vehicle, the rig at the
  /// figure-eight's centre heading along its long axis.
  geometry::SE3<double> RestPose() const;

 private:
  TrajectoryOptions options_;
  Eigen::Matrix3d R_rest_ = Eigen::Matrix3d::Identity();
  // Handheld / agile.
  std::array<SinusoidChannel, 3> position_{};     // right, forward, up [m]
  std::array<SinusoidChannel, 3> orientation_{};  // yaw, pitch, roll [rad]
  // Vehicle figure-eight.
  double half_length_m_ = 0.0;   // A
  double width_m_ = 0.0;         // B
  double lap_rate_radps_ = 0.0;  // w, signed: the direction the eight is driven
  double lap_phase_rad_ = 0.0;   // phi

  KinematicState EvaluateOscillation(double t_s) const;
  KinematicState EvaluateFigureEight(double t_s) const;
};

}  // namespace radcal::sim
