#include "radcal/calib/closed_form_calibration.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <string>

#include "radcal/core/median.hpp"
#include "radcal/geometry/project_to_so3.hpp"
#include "radcal/geometry/so3.hpp"

namespace radcal::calib {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;
using Vector12 = Eigen::Matrix<double, 12, 1>;
using Matrix12 = Eigen::Matrix<double, 12, 12>;
using geometry::Hat;

// Median of chi^2 with 3 degrees of freedom: divides the median squared whitened residual so that
// the robust scale is 1 for residuals that follow their covariance.
constexpr double kChi2Dof3Median = 2.365973884;
// Relative eigenvalue of a Jacobi-scaled normal matrix below which a direction counts as
// unconstrained (a standard deviation 1000 x that of the best determined one): a step along it
// would follow noise, so the minimum-norm solution leaves it alone.
constexpr double kRelativeRankTolerance = 1e-6;

// A radar frame that can be compared with the camera for every tau of the window.
struct Frame {
  Timestamp stamp;
  Vector3d v_r;
  Matrix3d information;  // (Sigma_v + floor^2 I)^-1 [s^2/m^2]
  double inv_variance;   // 1 / (trace(Sigma_v) / 3 + floor^2) [s^2/m^2]
};

// Minimum-norm solution of N x = g for a symmetric positive semi-definite N, after scaling every
// unknown to a unit diagonal (Jacobi) so that the rank test compares like with like. Also returns
// the eigen decomposition of the scaled matrix, whose eigenvalues are the squared singular values
// of the column-normalised design.
template <int N>
struct ScaledSolve {
  Eigen::Matrix<double, N, 1> x;
  Eigen::Matrix<double, N, 1> eigenvalues;   // ascending
  Eigen::Matrix<double, N, N> eigenvectors;  // in the scaled unknowns
};

template <int N>
ScaledSolve<N> SolveScaled(const Eigen::Matrix<double, N, N>& normal,
                           const Eigen::Matrix<double, N, 1>& rhs) {
  Eigen::Matrix<double, N, 1> d;
  for (int i = 0; i < N; ++i) d(i) = normal(i, i) > 0.0 ? 1.0 / std::sqrt(normal(i, i)) : 0.0;
  const Eigen::Matrix<double, N, N> scaled = d.asDiagonal() * normal * d.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, N, N>> eig(scaled);
  ScaledSolve<N> out;
  out.eigenvalues = eig.eigenvalues();
  out.eigenvectors = eig.eigenvectors();
  const double cutoff = kRelativeRankTolerance * std::max(out.eigenvalues(N - 1), 0.0);
  const Eigen::Matrix<double, N, 1> scaled_rhs = d.asDiagonal() * rhs;
  Eigen::Matrix<double, N, 1> y = Eigen::Matrix<double, N, 1>::Zero();
  for (int k = 0; k < N; ++k) {
    if (out.eigenvalues(k) > cutoff) {
      y += (out.eigenvectors.col(k).dot(scaled_rhs) / out.eigenvalues(k)) * out.eigenvectors.col(k);
    }
  }
  out.x = d.asDiagonal() * y;
  return out;
}

// Solution of N x = g with every unknown in units of its degeneracy threshold (units), leaving
// out the directions whose standard deviation exceeds kMaxStepSigma thresholds: the data do not
// determine them, so a step along them would only follow the noise (for a car, t_cr along the
// yaw axis runs off to kilometres); they keep their current value.
constexpr double kMaxStepSigma = 10.0;

Eigen::VectorXd SolveInUnits(const Eigen::MatrixXd& normal, const Eigen::VectorXd& rhs,
                             const Eigen::VectorXd& units) {
  const Eigen::MatrixXd scaled = units.asDiagonal() * normal * units.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(scaled);
  const Eigen::VectorXd scaled_rhs = units.asDiagonal() * rhs;
  const double cutoff = 1.0 / (kMaxStepSigma * kMaxStepSigma);
  Eigen::VectorXd y = Eigen::VectorXd::Zero(rhs.size());
  for (int k = 0; k < rhs.size(); ++k) {
    const double lambda = eig.eigenvalues()(k);
    if (lambda > cutoff) {
      y += (eig.eigenvectors().col(k).dot(scaled_rhs) / lambda) * eig.eigenvectors().col(k);
    }
  }
  return units.asDiagonal() * y;
}

// Robust scale of whitened residuals from their squared norms: sqrt(median / chi^2_3 median).
double RobustScale(const std::vector<double>& z2) {
  const double scale = std::sqrt(Median(z2) / kChi2Dof3Median);
  return std::max(scale, 1e-12);
}

double HuberWeight(double z, double k) {
  return z <= k ? 1.0 : k / z;
}
double HuberLoss(double z, double k) {
  return z <= k ? 0.5 * z * z : k * (z - 0.5 * k);
}

// The linear fit at one tau.
struct LinearFit {
  Vector12 x = Vector12::Zero();  // [vec(A) column-major; b]
  double cost = 0.0;
  ScaledSolve<12> solve;
  // The normal matrix per unit weight with the A block divided by the RMS radar speed and the b
  // block by the RMS camera rate (one factor per block, so a column that holds only noise stays
  // small instead of being normalised up): its eigenvalues are the squared singular values that
  // ClosedFormDegeneracy reports.
  Matrix12 normal_block_scaled = Matrix12::Zero();
};

Matrix3d AFromX(const Vector12& x) {
  Matrix3d A;
  for (int j = 0; j < 3; ++j) A.col(j) = x.segment<3>(3 * j);
  return A;
}

class ClosedFormSolver {
 public:
  ClosedFormSolver(const CameraVelocity& camera, std::vector<Frame> frames,
                   const ClosedFormOptions& options)
      : camera_(camera),
        frames_(std::move(frames)),
        options_(options),
        motion_(frames_.size()),
        robust_(frames_.size(), 1.0),
        z2_(frames_.size(), 0.0) {}

  // Camera motion at t + tau of every frame (all inside the spline by construction).
  void EvaluateCamera(Duration tau) {
    for (std::size_t i = 0; i < frames_.size(); ++i) {
      const std::optional<CameraVelocitySample> sample = camera_.Evaluate(frames_[i].stamp + tau);
      assert(sample.has_value());
      motion_[i] = *sample;
    }
  }

  // Step 2 of the header: Huber-reweighted linear least squares at the current camera motion.
  LinearFit FitLinear() {
    std::fill(robust_.begin(), robust_.end(), 1.0);
    LinearFit fit;
    double scale = 1.0;
    for (int iteration = 0; iteration < options_.linear_iterations; ++iteration) {
      Matrix12 normal = Matrix12::Zero();
      Vector12 rhs = Vector12::Zero();
      Eigen::Matrix<double, 3, 12> M;
      for (std::size_t i = 0; i < frames_.size(); ++i) {
        DesignRows(i, &M);
        const double w = robust_[i] * frames_[i].inv_variance;
        normal.selfadjointView<Eigen::Lower>().rankUpdate(M.transpose(), w);
        rhs.noalias() += w * M.transpose() * motion_[i].v_c;
      }
      normal = normal.selfadjointView<Eigen::Lower>();
      fit.solve = SolveScaled<12>(normal, rhs);
      const double trace_A = normal.topLeftCorner<9, 9>().trace();
      const double trace_b = normal.bottomRightCorner<3, 3>().trace();
      Vector12 d;
      d.head<9>().setConstant(trace_A > 0.0 ? std::sqrt(3.0 / trace_A) : 0.0);
      d.tail<3>().setConstant(trace_b > 0.0 ? std::sqrt(3.0 / trace_b) : 0.0);
      fit.normal_block_scaled = d.asDiagonal() * normal * d.asDiagonal();
      fit.x = fit.solve.x;
      // |A|_F = sqrt(3) / s for A = R / s; whitening in metric units needs s.
      const double norm_A = AFromX(fit.x).norm();
      const double s = norm_A > 0.0 ? std::sqrt(3.0) / norm_A : 1.0;
      for (std::size_t i = 0; i < frames_.size(); ++i) {
        DesignRows(i, &M);
        const Vector3d r = motion_[i].v_c - M * fit.x;
        z2_[i] = r.squaredNorm() * s * s * frames_[i].inv_variance;
      }
      scale = RobustScale(z2_);
      for (std::size_t i = 0; i < frames_.size(); ++i) {
        robust_[i] = HuberWeight(std::sqrt(z2_[i]) / scale, options_.huber_threshold);
      }
    }
    fit.cost = 0.0;
    for (std::size_t i = 0; i < frames_.size(); ++i) {
      fit.cost += HuberLoss(std::sqrt(z2_[i]) / scale, options_.huber_threshold);
    }
    fit.cost *= scale * scale;
    return fit;
  }

  // Step 5, (s, t_cr) given R_cr. metric: s stays 1.
  void SolveScaleTranslation(const Matrix3d& R, double* s, Vector3d* t) const {
    const Matrix3d Rt = R.transpose();
    Eigen::Matrix4d normal = Eigen::Matrix4d::Zero();
    Eigen::Vector4d rhs = Eigen::Vector4d::Zero();
    Eigen::Matrix<double, 3, 4> J;
    for (std::size_t i = 0; i < frames_.size(); ++i) {
      if (robust_[i] == 0.0) continue;
      J.col(0) = Rt * motion_[i].v_c;
      J.rightCols<3>() = Rt * Hat<double>(motion_[i].omega_c_radps);
      const Eigen::Matrix<double, 4, 3> JtW = robust_[i] * J.transpose() * frames_[i].information;
      normal.noalias() += JtW * J;
      rhs.noalias() += JtW * frames_[i].v_r;
    }
    if (options_.metric) {
      // v_r - R^T v_c = R^T Hat(omega) t: move the known s = 1 column to the right-hand side.
      const Eigen::Vector3d rhs_t = rhs.tail<3>() - normal.block<3, 1>(1, 0);
      const Eigen::Matrix3d normal_t = normal.bottomRightCorner<3, 3>();
      *s = 1.0;
      *t = SolveInUnits(normal_t, rhs_t,
                        Eigen::Vector3d::Constant(options_.max_translation_sigma_m));
      return;
    }
    // In the units of the thresholds: s relative to its current value.
    Eigen::Vector4d units;
    units(0) = options_.max_relative_scale_sigma * std::abs(*s);
    units.tail<3>().setConstant(options_.max_translation_sigma_m);
    const Eigen::VectorXd x = SolveInUnits(normal, rhs, units);
    *s = x(0);
    *t = x.tail<3>();
  }

  // Step 5, R_cr given (s, t_cr): weighted Procrustes; nullopt when the targets span < 2 axes.
  std::optional<Matrix3d> SolveRotation(double s, const Vector3d& t) const {
    Matrix3d B = Matrix3d::Zero();
    for (std::size_t i = 0; i < frames_.size(); ++i) {
      if (robust_[i] == 0.0) continue;
      const Vector3d y = s * motion_[i].v_c + motion_[i].omega_c_radps.cross(t);
      B.noalias() += (robust_[i] * frames_[i].inv_variance) * y * frames_[i].v_r.transpose();
    }
    return geometry::ProjectToSO3<double>(B);
  }

  // Squared whitened residuals of the constrained model into z2_.
  void ConstrainedResiduals(const Matrix3d& R, double s, const Vector3d& t) {
    for (std::size_t i = 0; i < frames_.size(); ++i) {
      const Vector3d r = Residual(i, R, s, t);
      z2_[i] = r.dot(frames_[i].information * r);
    }
  }

  Vector3d Residual(std::size_t i, const Matrix3d& R, double s, const Vector3d& t) const {
    const Vector3d y = s * motion_[i].v_c + motion_[i].omega_c_radps.cross(t);
    return frames_[i].v_r - R.transpose() * y;
  }

  // 3 x P Jacobian of Residual(i) in [rotation (left, in c) | t_cr | ds / s (unless metric) |
  // tau] (thesis eq. 5.55 for this residual).
  void ConstrainedJacobian(std::size_t i, const Matrix3d& R, double s, const Vector3d& t,
                           Eigen::MatrixXd* J) const {
    const CameraVelocitySample& m = motion_[i];
    const Matrix3d Rt = R.transpose();
    const Vector3d y = s * m.v_c + m.omega_c_radps.cross(t);
    // r = v_r - R^T y and R <- Exp(delta) R: R^T y <- R^T (y - delta x y) = R^T (y + Hat(y) delta).
    J->block<3, 3>(0, 0) = -Rt * Hat<double>(y);
    J->block<3, 3>(0, 3) = -Rt * Hat<double>(m.omega_c_radps);
    if (!options_.metric) J->col(6) = -Rt * (s * m.v_c);
    J->col(J->cols() - 1) = -Rt * (s * m.dv_c_dt + m.alpha_c_radps2.cross(t));
  }

  int num_parameters() const { return options_.metric ? 7 : 8; }

  // The degeneracy thresholds of [rotation | t_cr | ds / s | tau], the unit of each parameter.
  Eigen::VectorXd Units() const {
    const int P = num_parameters();
    Eigen::VectorXd unit(P);
    unit.segment<3>(0).setConstant(options_.max_rotation_sigma_rad);
    unit.segment<3>(3).setConstant(options_.max_translation_sigma_m);
    if (!options_.metric) unit(6) = options_.max_relative_scale_sigma;
    unit(P - 1) = options_.max_time_offset_sigma_s;
    return unit;
  }

  // One Gauss-Newton step on (R, t, s, tau) with the current robust weights, in the units of the
  // degeneracy thresholds so that the rank test of SolveScaled is meaningful; tau stays within
  // the window, where every frame has a camera motion.
  void GaussNewtonStep(Matrix3d* R, double* s, Vector3d* t, Duration* tau) {
    const int P = num_parameters();
    Eigen::MatrixXd normal = Eigen::MatrixXd::Zero(P, P);
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(P);
    Eigen::MatrixXd J(3, P);
    for (std::size_t i = 0; i < frames_.size(); ++i) {
      if (robust_[i] == 0.0) continue;
      ConstrainedJacobian(i, *R, *s, *t, &J);
      const Eigen::MatrixXd JtW = robust_[i] * J.transpose() * frames_[i].information;
      normal.noalias() += JtW * J;
      rhs.noalias() -= JtW * Residual(i, *R, *s, *t);
    }
    const Eigen::VectorXd delta = SolveInUnits(normal, rhs, Units());
    *R = geometry::ExpSO3<double>(Vector3d(delta.head<3>())) * *R;
    *t += delta.segment<3>(3);
    if (!options_.metric) *s *= std::exp(delta(6));
    const std::int64_t window_ns = DurationFromSeconds(options_.time_offset_window_s).count();
    const std::int64_t tau_ns = std::clamp<std::int64_t>(
        tau->count() + std::llround(delta(P - 1) * 1e9), -window_ns, window_ns);
    *tau = Duration(tau_ns);
    EvaluateCamera(*tau);
  }

  void SetHuberWeights(double scale) {
    for (std::size_t i = 0; i < frames_.size(); ++i) {
      robust_[i] = HuberWeight(std::sqrt(z2_[i]) / scale, options_.huber_threshold);
    }
  }

  std::size_t size() const { return frames_.size(); }
  const Frame& frame(std::size_t i) const { return frames_[i]; }
  const CameraVelocitySample& motion(std::size_t i) const { return motion_[i]; }
  std::vector<double>& robust() { return robust_; }
  const std::vector<double>& z2() const { return z2_; }

 private:
  // Rows of v_c = A v_r - Hat(omega_c) b for frame i: A v_r = sum_j v_r(j) A.col(j).
  void DesignRows(std::size_t i, Eigen::Matrix<double, 3, 12>* M) const {
    const Vector3d& v = frames_[i].v_r;
    for (int j = 0; j < 3; ++j) M->block<3, 3>(0, 3 * j) = v(j) * Matrix3d::Identity();
    M->rightCols<3>() = -Hat<double>(motion_[i].omega_c_radps);
  }

  const CameraVelocity& camera_;
  std::vector<Frame> frames_;
  const ClosedFormOptions& options_;
  std::vector<CameraVelocitySample> motion_;
  std::vector<double> robust_;
  std::vector<double> z2_;
};

std::string AxisWord(const Vector3d& axis) {
  int i = 0;
  axis.cwiseAbs().maxCoeff(&i);
  static const char* const kNames[] = {"x", "y", "z"};
  return kNames[i];
}

std::string OtherAxes(const Vector3d& axis) {
  int i = 0;
  axis.cwiseAbs().maxCoeff(&i);
  static const char* const kOthers[] = {"y or z", "x or z", "x or y"};
  return kOthers[i];
}

std::string FormatAxis(const Vector3d& a) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "(%.2f, %.2f, %.2f)", a.x(), a.y(), a.z());
  return buffer;
}

std::string FormatNumber(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.3g", value);
  return buffer;
}

// Step 6: the information of the constrained model at the solution.
void AnalyseDegeneracy(const ClosedFormSolver& solver, const ClosedFormOptions& options,
                       const Matrix3d& R, double s, const Vector3d& t, double noise_scale,
                       const std::vector<bool>& used, ClosedFormDegeneracy* out) {
  const int P = options.metric ? 7 : 8;
  const int tau_col = P - 1;
  Eigen::MatrixXd information = Eigen::MatrixXd::Zero(P, P);
  Eigen::MatrixXd J(3, P);
  for (std::size_t i = 0; i < solver.size(); ++i) {
    if (!used[i]) continue;
    solver.ConstrainedJacobian(i, R, s, t, &J);
    information.noalias() += J.transpose() * solver.frame(i).information * J;
  }
  information /= noise_scale * noise_scale;

  Eigen::VectorXd unit(P);
  unit.segment<3>(0).setConstant(options.max_rotation_sigma_rad);
  unit.segment<3>(3).setConstant(options.max_translation_sigma_m);
  if (!options.metric) unit(6) = options.max_relative_scale_sigma;
  unit(tau_col) = options.max_time_offset_sigma_s;
  const Eigen::MatrixXd normalized = unit.asDiagonal() * information * unit.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(normalized);
  const Eigen::VectorXd& lambda = eig.eigenvalues();  // ascending
  const double cutoff = kRelativeRankTolerance * std::max(lambda(P - 1), 0.0);
  const double inf = std::numeric_limits<double>::infinity();

  out->num_parameters = P;
  out->normalized_sigmas.resize(P);
  for (int k = 0; k < P; ++k)
    out->normalized_sigmas(k) = lambda(k) > cutoff ? 1.0 / std::sqrt(lambda(k)) : inf;
  out->weakest_direction = eig.eigenvectors().col(0);

  // Marginal standard deviations: infinite for a parameter that an unconstrained direction moves.
  Eigen::VectorXd marginal(P);
  for (int p = 0; p < P; ++p) {
    double variance = 0.0;
    for (int k = 0; k < P; ++k) {
      const double v = eig.eigenvectors()(p, k);
      if (lambda(k) > cutoff) {
        variance += v * v / lambda(k);
      } else if (std::abs(v) > 1e-6) {
        variance = inf;
      }
    }
    marginal(p) = std::sqrt(variance) * unit(p);
  }
  out->rotation_sigma_rad = marginal.segment<3>(0);
  out->translation_sigma_m = marginal.segment<3>(3);
  out->relative_scale_sigma = options.metric ? 0.0 : marginal(6);
  out->time_offset_sigma_s = marginal(tau_col);

  const Eigen::VectorXd& v = out->weakest_direction;
  const double rotation_part = v.segment<3>(0).norm();
  const double translation_part = v.segment<3>(3).norm();
  const double scale_part = options.metric ? 0.0 : std::abs(v(6));
  const double tau_part = std::abs(v(tau_col));
  const double largest = std::max({rotation_part, translation_part, scale_part, tau_part});
  const double weakest_sigma = out->normalized_sigmas(0);
  out->degenerate = !(weakest_sigma <= 1.0);
  const std::string how_weak = std::isinf(weakest_sigma)
                                   ? "is not excited at all"
                                   : "is weakly excited (standard deviation " +
                                         FormatNumber(weakest_sigma) + " x its threshold)";
  out->weakest_axis_c.setZero();
  if (largest == rotation_part) {
    out->weakest_parameter = ClosedFormParameter::kRotation;
    out->weakest_axis_c = v.segment<3>(0) / rotation_part;
    out->description = "rotation about camera axis " + FormatAxis(out->weakest_axis_c) +
                       " (mostly " + AxisWord(out->weakest_axis_c) + ") " + how_weak +
                       ": translate along camera " + OtherAxes(out->weakest_axis_c);
  } else if (largest == translation_part) {
    out->weakest_parameter = ClosedFormParameter::kTranslation;
    out->weakest_axis_c = v.segment<3>(3) / translation_part;
    out->description = "translation along camera axis " + FormatAxis(out->weakest_axis_c) +
                       " (mostly " + AxisWord(out->weakest_axis_c) + ") " + how_weak +
                       ": rotate about camera " + OtherAxes(out->weakest_axis_c);
  } else if (largest == scale_part) {
    out->weakest_parameter = ClosedFormParameter::kScale;
    out->description = "the scale " + how_weak + ": translate faster or farther";
  } else {
    out->weakest_parameter = ClosedFormParameter::kTimeOffset;
    out->description = "the time offset " + how_weak + ": speed up, slow down and turn more often";
  }
}

Error Fail(const std::string& message) {
  return Error{ErrorCode::kFailedPrecondition, "closed form: " + message};
}

}  // namespace

Result<ClosedFormResult> SolveClosedForm(const CameraVelocity& camera,
                                         const std::vector<ClosedFormRadarSample>& radar,
                                         const ClosedFormOptions& options) {
  std::string option_error;
  if (!options.IsValid(&option_error)) {
    return Error{ErrorCode::kInvalidArgument, "closed form options: " + option_error};
  }
  const Duration window = DurationFromSeconds(options.time_offset_window_s);
  const double floor2 = options.velocity_sigma_floor_mps * options.velocity_sigma_floor_mps;

  // Step 1: usable frames.
  std::vector<Frame> frames;
  frames.reserve(radar.size());
  for (const ClosedFormRadarSample& sample : radar) {
    if (!sample.v_r_mps.allFinite() || !sample.covariance_v_r.allFinite()) continue;
    if (!camera.Contains(sample.stamp - window) || !camera.Contains(sample.stamp + window)) {
      continue;
    }
    const Matrix3d covariance = 0.5 * (sample.covariance_v_r + sample.covariance_v_r.transpose()) +
                                floor2 * Matrix3d::Identity();
    const Eigen::LLT<Matrix3d> llt(covariance);
    if (llt.info() != Eigen::Success) continue;  // not a covariance even with the floor
    frames.push_back(Frame{sample.stamp, sample.v_r_mps, llt.solve(Matrix3d::Identity()),
                           3.0 / covariance.trace()});
  }
  ClosedFormResult result;
  result.frames_total = radar.size();
  result.frames_usable = frames.size();
  if (frames.size() < options.min_frames) {
    return Fail(std::to_string(frames.size()) + " of " + std::to_string(radar.size()) +
                " radar ego-velocities fall inside the camera trajectory (" +
                std::to_string(camera.begin().seconds()) + " s to " +
                std::to_string(camera.end().seconds()) + " s) for every time offset within +-" +
                std::to_string(ToSeconds(window)) + " s; at least " +
                std::to_string(options.min_frames) + " are needed");
  }

  ClosedFormSolver solver(camera, std::move(frames), options);
  auto cost_at = [&](Duration tau) {
    solver.EvaluateCamera(tau);
    const double cost = solver.FitLinear().cost;
    result.cost_curve.push_back({ToSeconds(tau), cost});
    return cost;
  };

  // Step 3: coarse grid, then golden section in the two cells around the best grid point.
  const std::int64_t step_ns = options.time_offset_grid_step.count();
  const std::int64_t window_ns = window.count();
  std::vector<std::int64_t> grid;
  for (std::int64_t tau_ns = -window_ns; tau_ns < window_ns; tau_ns += step_ns)
    grid.push_back(tau_ns);
  grid.push_back(window_ns);
  std::size_t best = 0;
  double best_cost = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < grid.size(); ++k) {
    const double cost = cost_at(Duration(grid[k]));
    if (cost < best_cost) {
      best_cost = cost;
      best = k;
    }
  }
  double lo = static_cast<double>(grid[best > 0 ? best - 1 : 0]);
  double hi = static_cast<double>(grid[std::min(best + 1, grid.size() - 1)]);
  double tau_best_ns = static_cast<double>(grid[best]);
  const double golden = 0.5 * (std::sqrt(5.0) - 1.0);
  const double tolerance_ns = static_cast<double>(options.time_offset_tolerance.count());
  if (hi - lo > tolerance_ns) {
    double x1 = hi - golden * (hi - lo);
    double x2 = lo + golden * (hi - lo);
    double f1 = cost_at(Duration(std::llround(x1)));
    double f2 = cost_at(Duration(std::llround(x2)));
    while (hi - lo > tolerance_ns) {
      if (f1 < f2) {
        hi = x2;
        x2 = x1;
        f2 = f1;
        x1 = hi - golden * (hi - lo);
        f1 = cost_at(Duration(std::llround(x1)));
      } else {
        lo = x1;
        x1 = x2;
        f1 = f2;
        x2 = lo + golden * (hi - lo);
        f2 = cost_at(Duration(std::llround(x2)));
      }
    }
    const double f_min = std::min(f1, f2);
    if (f_min < best_cost) {
      best_cost = f_min;
      tau_best_ns = f1 < f2 ? x1 : x2;
    }
  }
  std::sort(result.cost_curve.begin(), result.cost_curve.end(),
            [](const ClosedFormCostSample& a, const ClosedFormCostSample& b) {
              return a.time_offset_s < b.time_offset_s;
            });
  const Duration tau(std::llround(tau_best_ns));
  result.time_offset_at_window_edge = best == 0 || best + 1 == grid.size();

  // Step 4: the linear fit at the best tau and its projection onto (1 / s) SO(3).
  solver.EvaluateCamera(tau);
  const LinearFit linear = solver.FitLinear();
  result.A = AFromX(linear.x);
  result.b = linear.x.tail<3>();
  result.A_singular_values = Eigen::JacobiSVD<Matrix3d>(result.A).singularValues();
  {
    const Eigen::SelfAdjointEigenSolver<Matrix12> eig(linear.normal_block_scaled);
    for (int k = 0; k < 12; ++k) {
      result.degeneracy.linear_singular_values(k) = std::sqrt(std::max(eig.eigenvalues()(k), 0.0));
    }
    result.degeneracy.linear_weakest_direction = eig.eigenvectors().col(0);
  }
  const Eigen::Vector3d& sv = result.A_singular_values;
  if (result.A.determinant() < 0.0 && sv(2) > 0.5 * sv(0)) {
    return Fail("the linear fit at tau = " + std::to_string(result.time_offset_s) +
                " s is a reflection (det(A) < 0), which no rigid mount gives: check that the "
                "poses are T_wc (camera in world) and that both frames are right-handed");
  }
  const std::optional<Matrix3d> projected = geometry::ProjectToSO3<double>(result.A);
  if (!projected) {
    return Fail("the linear fit at tau = " + std::to_string(result.time_offset_s) +
                " s has rank < 2: the radar velocities do not span two directions");
  }
  Matrix3d R = *projected;
  const double inv_s = (R.transpose() * result.A).trace() / 3.0;
  if (!(inv_s > 0.0)) {
    return Fail("the linear fit gives a non-positive scale (trace(R^T A) = " +
                std::to_string(3.0 * inv_s) + ")");
  }
  double s = options.metric ? 1.0 : 1.0 / inv_s;
  Vector3d t = result.b / inv_s;

  // Step 5: alternate (s, t) | R and R | (s, t) with Huber weights, then reject outliers.
  std::vector<double>& robust = solver.robust();
  std::fill(robust.begin(), robust.end(), 1.0);
  double noise_scale = 1.0;
  auto alternate = [&]() -> bool {
    solver.SolveScaleTranslation(R, &s, &t);
    const std::optional<Matrix3d> R_next = solver.SolveRotation(s, t);
    if (!R_next) return false;
    R = *R_next;
    solver.SolveScaleTranslation(R, &s, &t);
    return true;
  };
  auto reweight = [&]() {
    solver.ConstrainedResiduals(R, s, t);
    noise_scale = RobustScale(solver.z2());
    solver.SetHuberWeights(noise_scale);
  };
  for (int iteration = 0; iteration < options.refinement_iterations; ++iteration) {
    if (!alternate()) return Fail("the camera velocities do not span two directions");
    reweight();
  }
  // Then all of (R, t, s, tau) together: the linear fit's tau is not the constrained model's.
  Duration tau_refined = tau;
  for (int iteration = 0; iteration < options.refinement_iterations; ++iteration) {
    solver.GaussNewtonStep(&R, &s, &t, &tau_refined);
    reweight();
  }
  std::vector<bool> used(solver.size());
  for (std::size_t i = 0; i < solver.size(); ++i) {
    used[i] = solver.z2()[i] <= options.outlier_chi2 * noise_scale * noise_scale;
    robust[i] = used[i] ? 1.0 : 0.0;
  }
  result.frames_used = static_cast<std::size_t>(std::count(used.begin(), used.end(), true));
  result.frames_rejected = solver.size() - result.frames_used;
  if (result.frames_used < options.min_frames) {
    return Fail("only " + std::to_string(result.frames_used) + " of " +
                std::to_string(solver.size()) + " frames agree with the fitted model; at least " +
                std::to_string(options.min_frames) + " are needed");
  }
  for (int iteration = 0; iteration < options.refinement_iterations; ++iteration) {
    solver.GaussNewtonStep(&R, &s, &t, &tau_refined);
  }
  if (!(s > 0.0 && std::isfinite(s)) || !R.allFinite() || !t.allFinite()) {
    return Fail("the refined scale is not positive (s = " + std::to_string(s) + ")");
  }
  result.time_offset_s = ToSeconds(tau_refined);
  result.time_offset_at_window_edge =
      result.time_offset_at_window_edge || std::abs(tau_refined.count()) > window_ns - step_ns;
  result.R_cr = R;
  result.t_cr_m = t;
  result.scale = s;

  // Residual statistics on the used frames.
  solver.ConstrainedResiduals(R, s, t);
  std::vector<double> norms;
  std::vector<double> used_z2;
  double sum_sq = 0.0;
  for (std::size_t i = 0; i < solver.size(); ++i) {
    if (!used[i]) continue;
    const double n = solver.Residual(i, R, s, t).norm();
    norms.push_back(n);
    used_z2.push_back(solver.z2()[i]);
    sum_sq += n * n;
  }
  const double count = static_cast<double>(norms.size());
  result.rms_residual_mps = std::sqrt(sum_sq / count);
  result.median_residual_mps = Median(norms);
  double sum_z2 = 0.0;
  for (const double z2 : used_z2) sum_z2 += z2;
  result.chi2_per_dof = sum_z2 / (3.0 * count);
  result.noise_scale = RobustScale(used_z2);

  // Step 6.
  AnalyseDegeneracy(solver, options, R, s, t, result.noise_scale, used, &result.degeneracy);
  if (result.degeneracy.degenerate) {
    result.status = ClosedFormStatus::kDegenerate;
  } else if (result.time_offset_at_window_edge) {
    result.status = ClosedFormStatus::kTimeOffsetAtEdge;
  }
  return result;
}

}  // namespace radcal::calib
