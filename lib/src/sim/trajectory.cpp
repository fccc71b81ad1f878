#include "radcal/sim/trajectory.hpp"

#include <Eigen/Geometry>
#include <cassert>
#include <cmath>
#include <numbers>

namespace radcal::sim {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

/// Ranges from which one oscillation channel is drawn: the main term's amplitude and frequency, and
/// the second term as a fraction of the first (a faster, smaller wobble that breaks the
/// periodicity).
struct ChannelRange {
  double amplitude_min;
  double amplitude_max;
  double frequency_min_hz;
  double frequency_max_hz;
};

constexpr double kSecondAmplitudeMin = 0.1;
constexpr double kSecondAmplitudeMax = 0.25;
constexpr double kSecondFrequencyRatioMin = 1.6;
constexpr double kSecondFrequencyRatioMax = 2.6;

// Position channels (right, forward, up) [m, Hz] and orientation channels (yaw, pitch, roll)
// [rad, Hz]. Handheld: large, slow translation and gentle rotation; agile: small, quick translation
// and fast rotation (see trajectory.hpp for why it is not slower). Lateral and
// vertical motion and yaw/pitch are kept small enough that a checkerboard ahead stays in view.
constexpr std::array<ChannelRange, 3> kHandheldPosition = {
    {{0.35, 0.55, 0.15, 0.30}, {0.60, 0.90, 0.15, 0.30}, {0.18, 0.28, 0.15, 0.30}}};
constexpr std::array<ChannelRange, 3> kHandheldOrientation = {
    {{0.07, 0.12, 0.15, 0.35}, {0.05, 0.10, 0.15, 0.35}, {0.10, 0.20, 0.15, 0.35}}};
constexpr std::array<ChannelRange, 3> kAgilePosition = {
    {{0.08, 0.14, 0.45, 0.70}, {0.10, 0.16, 0.45, 0.70}, {0.05, 0.09, 0.45, 0.70}}};
constexpr std::array<ChannelRange, 3> kAgileOrientation = {
    {{0.14, 0.20, 0.45, 0.70}, {0.10, 0.15, 0.45, 0.70}, {0.35, 0.60, 0.45, 0.70}}};

// Figure-eight: half length A [m], width B [m], lap period T [s]. The speed lies between
// B 2 pi / T >= 11 * 2 pi / 32 = 2.16 m/s and sqrt(A^2 + B^2) 2 pi / T <= 29.7 * 2 pi / 24 = 7.77
// m/s.
constexpr double kEightHalfLengthMin = 18.0;
constexpr double kEightHalfLengthMax = 25.0;
constexpr double kEightWidthMin = 11.0;
constexpr double kEightWidthMax = 16.0;
constexpr double kEightPeriodMin = 24.0;
constexpr double kEightPeriodMax = 32.0;

SinusoidChannel DrawChannel(const ChannelRange& range, Random& rng) {
  SinusoidChannel channel;
  SinusoidTerm& main = channel.terms[0];
  main.amplitude = rng.Uniform(range.amplitude_min, range.amplitude_max);
  main.angular_frequency_radps =
      kTwoPi * rng.Uniform(range.frequency_min_hz, range.frequency_max_hz);
  main.phase_rad = rng.Uniform(0.0, kTwoPi);
  SinusoidTerm& wobble = channel.terms[1];
  wobble.amplitude = main.amplitude * rng.Uniform(kSecondAmplitudeMin, kSecondAmplitudeMax);
  wobble.angular_frequency_radps = main.angular_frequency_radps *
                                   rng.Uniform(kSecondFrequencyRatioMin, kSecondFrequencyRatioMax);
  wobble.phase_rad = rng.Uniform(0.0, kTwoPi);
  return channel;
}

Eigen::Matrix3d RotationAbout(const Eigen::Vector3d& axis, double angle_rad) {
  return Eigen::AngleAxisd(angle_rad, axis).toRotationMatrix();
}

}  // namespace

const char* ToString(TrajectoryProfile profile) {
  switch (profile) {
    case TrajectoryProfile::kHandheld:
      return "handheld";
    case TrajectoryProfile::kAgile:
      return "agile";
    case TrajectoryProfile::kVehicle:
      return "vehicle";
  }
  return "unknown";
}

std::optional<TrajectoryProfile> TrajectoryProfileFromString(std::string_view name) {
  for (const TrajectoryProfile p :
       {TrajectoryProfile::kHandheld, TrajectoryProfile::kAgile, TrajectoryProfile::kVehicle}) {
    if (name == ToString(p)) return p;
  }
  return std::nullopt;
}

bool TrajectoryOptions::IsValid(std::string* error) const {
  if (!center_s_m.allFinite()) {
    if (error) *error = "trajectory.center_s_m must be finite";
    return false;
  }
  if (!std::isfinite(heading_rad)) {
    if (error) *error = "trajectory.heading_rad must be finite";
    return false;
  }
  return true;
}

double SinusoidChannel::Derivative(double t_s, int order) const {
  assert(order >= 0 && order <= 2);
  double sum = 0.0;
  for (const SinusoidTerm& term : terms) {
    const double w = term.angular_frequency_radps;
    const double arg = w * t_s + term.phase_rad;
    switch (order) {
      case 0:
        sum += term.amplitude * std::sin(arg);
        break;
      case 1:
        sum += term.amplitude * w * std::cos(arg);
        break;
      default:
        sum -= term.amplitude * w * w * std::sin(arg);
        break;
    }
  }
  return sum;
}

Trajectory Trajectory::Generate(const TrajectoryOptions& options, Random& rng) {
  assert(options.IsValid(nullptr));
  Trajectory trajectory;
  trajectory.options_ = options;
  trajectory.R_rest_ = RotationAbout(Eigen::Vector3d::UnitZ(), options.heading_rad);
  switch (options.profile) {
    case TrajectoryProfile::kHandheld:
    case TrajectoryProfile::kAgile: {
      const bool handheld = options.profile == TrajectoryProfile::kHandheld;
      const auto& position_ranges = handheld ? kHandheldPosition : kAgilePosition;
      const auto& orientation_ranges = handheld ? kHandheldOrientation : kAgileOrientation;
      for (std::size_t i = 0; i < 3; ++i) {
        trajectory.position_[i] = DrawChannel(position_ranges[i], rng);
      }
      for (std::size_t i = 0; i < 3; ++i) {
        trajectory.orientation_[i] = DrawChannel(orientation_ranges[i], rng);
      }
      break;
    }
    case TrajectoryProfile::kVehicle: {
      trajectory.half_length_m_ = rng.Uniform(kEightHalfLengthMin, kEightHalfLengthMax);
      trajectory.width_m_ = rng.Uniform(kEightWidthMin, kEightWidthMax);
      const double period_s = rng.Uniform(kEightPeriodMin, kEightPeriodMax);
      trajectory.lap_rate_radps_ = rng.Sign() * kTwoPi / period_s;
      trajectory.lap_phase_rad_ = rng.Uniform(0.0, kTwoPi);
      break;
    }
  }
  return trajectory;
}

geometry::SE3<double> Trajectory::RestPose() const {
  if (options_.profile == TrajectoryProfile::kVehicle) {
    // Forward (y) along the eight's long axis, which is the local x axis rotated by the heading.
    return {R_rest_ * RotationAbout(Eigen::Vector3d::UnitZ(), -std::numbers::pi / 2.0),
            options_.center_s_m};
  }
  return {R_rest_, options_.center_s_m};
}

KinematicState Trajectory::Evaluate(double t_s) const {
  return options_.profile == TrajectoryProfile::kVehicle ? EvaluateFigureEight(t_s)
                                                         : EvaluateOscillation(t_s);
}

KinematicState Trajectory::EvaluateOscillation(double t_s) const {
  KinematicState state;
  Eigen::Vector3d d;
  Eigen::Vector3d d_dot;
  Eigen::Vector3d d_ddot;
  for (int i = 0; i < 3; ++i) {
    const auto& channel = position_[static_cast<std::size_t>(i)];
    d[i] = channel.Derivative(t_s, 0);
    d_dot[i] = channel.Derivative(t_s, 1);
    d_ddot[i] = channel.Derivative(t_s, 2);
  }
  state.T_sx.t = options_.center_s_m + R_rest_ * d;
  state.v_s_mps = R_rest_ * d_dot;
  state.a_s_mps2 = R_rest_ * d_ddot;

  // R = R_rest F_1 F_2 F_3 with F_i = Exp(theta_i e_i). For a product A B the body rates are
  //   omega_AB = B^T omega_A + omega_B,
  //   alpha_AB = B^T alpha_A - omega_B x (B^T omega_A) + alpha_B,
  // (from d(B^T)/dt = -Hat(omega_B) B^T), with omega_Fi = e_i theta_i', alpha_Fi = e_i theta_i''.
  // Folding from the last factor: Q is the product of the factors already folded.
  const std::array<Eigen::Vector3d, 3> axes = {Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitX(),
                                               Eigen::Vector3d::UnitY()};
  Eigen::Matrix3d Q = Eigen::Matrix3d::Identity();
  Eigen::Vector3d omega = Eigen::Vector3d::Zero();
  Eigen::Vector3d alpha = Eigen::Vector3d::Zero();
  for (int i = 2; i >= 0; --i) {
    const auto& channel = orientation_[static_cast<std::size_t>(i)];
    const Eigen::Vector3d& e = axes[static_cast<std::size_t>(i)];
    const Eigen::Vector3d Qt_e = Q.transpose() * e;
    const Eigen::Vector3d rate = Qt_e * channel.Derivative(t_s, 1);
    alpha += Qt_e * channel.Derivative(t_s, 2) - omega.cross(rate);
    omega += rate;
    Q = RotationAbout(e, channel.Derivative(t_s, 0)) * Q;
  }
  state.T_sx.R = R_rest_ * Q;
  state.omega_x_radps = omega;
  state.alpha_x_radps2 = alpha;
  return state;
}

KinematicState Trajectory::EvaluateFigureEight(double t_s) const {
  const double A = half_length_m_;
  const double B = width_m_;
  const double w = lap_rate_radps_;
  const double th = w * t_s + lap_phase_rad_;
  const double s1 = std::sin(th);
  const double c1 = std::cos(th);
  const double s2 = std::sin(2.0 * th);
  const double c2 = std::cos(2.0 * th);
  // x = A sin(th), y = (B/2) sin(2 th) and their time derivatives up to the third. The speed never
  // vanishes: x' = 0 needs cos(th) = 0, where |y'| = |B w cos(2 th)| = |B w|.
  const double x = A * s1;
  const double x1 = A * w * c1;
  const double x2 = -A * w * w * s1;
  const double x3 = -A * w * w * w * c1;
  const double y = 0.5 * B * s2;
  const double y1 = B * w * c2;
  const double y2 = -2.0 * B * w * w * s2;
  const double y3 = -4.0 * B * w * w * w * c2;

  // Heading h = atan2(y', x'); h' = N / D with N = x' y'' - y' x'', D = x'^2 + y'^2;
  // h'' = (N' D - N D') / D^2 with N' = x' y''' - y' x''', D' = 2 (x' x'' + y' y'').
  const double N = x1 * y2 - y1 * x2;
  const double D = x1 * x1 + y1 * y1;
  const double N1 = x1 * y3 - y1 * x3;
  const double D1 = 2.0 * (x1 * x2 + y1 * y2);
  const double heading = std::atan2(y1, x1);
  const double yaw_rate = N / D;
  const double yaw_accel = (N1 * D - N * D1) / (D * D);

  KinematicState state;
  state.T_sx.t = options_.center_s_m + R_rest_ * Eigen::Vector3d(x, y, 0.0);
  state.v_s_mps = R_rest_ * Eigen::Vector3d(x1, y1, 0.0);
  state.a_s_mps2 = R_rest_ * Eigen::Vector3d(x2, y2, 0.0);
  // Forward (body y) along the velocity: Rz(h - pi/2) e_y = (cos h, sin h, 0).
  state.T_sx.R =
      R_rest_ * RotationAbout(Eigen::Vector3d::UnitZ(), heading - std::numbers::pi / 2.0);
  state.omega_x_radps = Eigen::Vector3d(0.0, 0.0, yaw_rate);
  state.alpha_x_radps2 = Eigen::Vector3d(0.0, 0.0, yaw_accel);
  return state;
}

}  // namespace radcal::sim
