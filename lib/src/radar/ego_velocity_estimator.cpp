#include "radcal/radar/ego_velocity_estimator.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <limits>
#include <vector>

#include "radcal/radar/direction_noise.hpp"

namespace radcal::radar {

void detail::EgoVelocityWorkspace::clear() {
  index.clear();
  for (std::vector<double>* column : {&ux, &uy, &uz, &y, &gax, &gay, &gaz, &gex, &gey, &gez}) {
    column->clear();
  }
}

namespace {

using Workspace = detail::EgoVelocityWorkspace;

template <int D>
using Vec = Eigen::Matrix<double, D, 1>;
template <int D>
using Mat = Eigen::Matrix<double, D, D>;

/// A minimal sample whose unit directions span less volume than this is treated as degenerate:
/// its exact solution would amplify the Doppler noise by more than 1 / kMinSampleDeterminant.
constexpr double kMinSampleDeterminant = 1e-4;

/// SplitMix64 (Steele, Lea and Flood 2014): tiny state, passes BigCrush, and its numbers are
/// the same on every platform, unlike std:: distributions.
class SampleGenerator {
 public:
  explicit SampleGenerator(std::uint64_t seed) : state_(seed) {}

  std::uint64_t Next() {
    state_ += 0x9E3779B97F4A7C15ULL;
    std::uint64_t z = state_;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }

  /// Uniform in [0, n) by Lemire's multiply-shift on the top 32 bits; the bias, below n / 2^32,
  /// is irrelevant for frames of a few hundred points.
  std::uint32_t Index(std::uint32_t n) {
    return static_cast<std::uint32_t>(((Next() >> 32) * n) >> 32);
  }

 private:
  std::uint64_t state_;
};

template <int D>
Vec<D> Direction(const Workspace& ws, std::size_t i) {
  if constexpr (D == 3) {
    return {ws.ux[i], ws.uy[i], ws.uz[i]};
  } else {
    return {ws.ux[i], ws.uy[i]};
  }
}

/// The 2 x D matrix G_i with rows ga, ge: the Doppler residual spread of a velocity v is
/// |G_i v|^2 on top of the Doppler noise.
template <int D>
Eigen::Matrix<double, 2, D> DirectionNoise(const Workspace& ws, std::size_t i) {
  Eigen::Matrix<double, 2, D> G;
  if constexpr (D == 3) {
    G << ws.gax[i], ws.gay[i], ws.gaz[i], ws.gex[i], ws.gey[i], ws.gez[i];
  } else {
    G << ws.gax[i], ws.gay[i], ws.gex[i], ws.gey[i];
  }
  return G;
}

/// What makes a point an inlier of a velocity v.
struct InlierTest {
  double doppler_var;  // sigma_d^2 [m^2/s^2]
  double k2;           // (threshold in sigmas)^2
  double span;         // 2 v_max [m/s], used when unwrapping
  double max_folds;
};

/// Counts the inliers of velocity v; with kMark, also records them in ws.candidate and the
/// chosen fold in ws.y_unwrapped. kUnwrap folds each Doppler to the hypothesis nearest the
/// prediction, within max_folds. kPerPoint spreads each point's threshold by the angle noise that
/// v itself causes, k^2 (sigma_d^2 + |G_i v|^2); otherwise the threshold is the fixed
/// fixed_threshold2 (squared).
template <int D, bool kUnwrap, bool kMark, bool kPerPoint>
std::size_t Score(Workspace& ws, const Vec<D>& v, const InlierTest& test, double fixed_threshold2) {
  const double vx = v[0];
  const double vy = v[1];
  double vz = 0.0;
  if constexpr (D == 3) vz = v[2];
  std::size_t count = 0;
  const std::size_t n = ws.size();
  for (std::size_t i = 0; i < n; ++i) {
    const double predicted = ws.ux[i] * vx + ws.uy[i] * vy + ws.uz[i] * vz;
    double y = ws.y[i];
    if constexpr (kUnwrap) {
      const double fold =
          std::clamp(std::nearbyint((predicted - y) / test.span), -test.max_folds, test.max_folds);
      y += fold * test.span;
    }
    const double residual = y - predicted;
    double threshold2 = fixed_threshold2;
    if constexpr (kPerPoint) {
      const double a = ws.gax[i] * vx + ws.gay[i] * vy + ws.gaz[i] * vz;
      const double e = ws.gex[i] * vx + ws.gey[i] * vy + ws.gez[i] * vz;
      threshold2 = test.k2 * (test.doppler_var + a * a + e * e);
    }
    const bool inlier = residual * residual <= threshold2;
    count += inlier ? 1U : 0U;
    if constexpr (kMark) {
      ws.candidate[i] = inlier ? 1 : 0;
      ws.y_unwrapped[i] = y;
    }
  }
  return count;
}

template <int D>
struct Fit {
  Vec<D> v = Vec<D>::Zero();
  Mat<D> covariance = Mat<D>::Zero();
  Mat<D> normal_inverse = Mat<D>::Zero();  // (A^T A)^-1
  double residual_sigma_mps = 0.0;
  double direction_spread = 0.0;
  bool well_conditioned = false;
};

/// Normal matrix of the masked directions and its direction spread sqrt(lambda_min / N).
template <int D>
Mat<D> NormalMatrix(const Workspace& ws, const std::vector<std::uint8_t>& mask, std::size_t n,
                    double* spread) {
  Mat<D> AtA = Mat<D>::Zero();
  for (std::size_t i = 0; i < ws.size(); ++i) {
    if (!mask[i]) continue;
    const Vec<D> u = Direction<D>(ws, i);
    AtA.noalias() += u * u.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Mat<D>> eigen;
  eigen.computeDirect(AtA, Eigen::EigenvaluesOnly);
  const double lambda_min = std::max(eigen.eigenvalues()[0], 0.0);
  *spread = std::sqrt(lambda_min / static_cast<double>(n));
  return AtA;
}

/// Least squares on the masked points, y_unwrapped = A v (thesis eq. 5.6), covariance
/// sigma^2 (A^T A)^-1 with sigma^2 = e^T e / (N - d).
template <int D>
Fit<D> FitLeastSquares(const Workspace& ws, const std::vector<std::uint8_t>& mask, std::size_t n,
                       double min_spread) {
  Fit<D> fit;
  const Mat<D> AtA = NormalMatrix<D>(ws, mask, n, &fit.direction_spread);
  if (!(fit.direction_spread >= min_spread)) return fit;
  fit.well_conditioned = true;
  Vec<D> Aty = Vec<D>::Zero();
  for (std::size_t i = 0; i < ws.size(); ++i) {
    if (mask[i]) Aty += ws.y_unwrapped[i] * Direction<D>(ws, i);
  }
  fit.normal_inverse = AtA.inverse();
  const Mat<D>& AtA_inv = fit.normal_inverse;
  fit.v = AtA_inv * Aty;
  double ete = 0.0;
  for (std::size_t i = 0; i < ws.size(); ++i) {
    if (!mask[i]) continue;
    const double e = ws.y_unwrapped[i] - Direction<D>(ws, i).dot(fit.v);
    ete += e * e;
  }
  const double sigma2 = ete / static_cast<double>(n - D);
  fit.residual_sigma_mps = std::sqrt(sigma2);
  fit.covariance = sigma2 * AtA_inv;
  return fit;
}

/// Whitened residual rho_i = r_i / sqrt(s_i(v)) and its gradient w.r.t. v, with r_i = y_i - u_i.v
/// and s_i(v) = sigma_d^2 + |G_i v|^2.
template <int D>
double WhitenedResidual(const Workspace& ws, std::size_t i, const Vec<D>& v, double doppler_var,
                        Vec<D>* gradient) {
  const Vec<D> u = Direction<D>(ws, i);
  const Eigen::Matrix<double, 2, D> G = DirectionNoise<D>(ws, i);
  const Eigen::Vector2d Gv = G * v;
  const double s = doppler_var + Gv.squaredNorm();
  const double r = ws.y_unwrapped[i] - u.dot(v);
  const double inv_sqrt_s = 1.0 / std::sqrt(s);
  if (gradient) *gradient = -u * inv_sqrt_s - (r * inv_sqrt_s / s) * (G.transpose() * Gv);
  return r * inv_sqrt_s;
}

/// Orthogonal distance regression: minimises sum rho_i^2 by Gauss-Newton from the least-squares
/// fit, halving a step that does not decrease the cost; covariance (J^T J)^-1 chi^2 / (N - d).
template <int D>
Fit<D> FitOrthogonalDistance(const Workspace& ws, const std::vector<std::uint8_t>& mask,
                             std::size_t n, double min_spread, double doppler_var,
                             int max_iterations) {
  Fit<D> fit = FitLeastSquares<D>(ws, mask, n, min_spread);
  if (!fit.well_conditioned) return fit;
  const auto cost = [&](const Vec<D>& v) {
    double chi2 = 0.0;
    for (std::size_t i = 0; i < ws.size(); ++i) {
      if (!mask[i]) continue;
      const double rho = WhitenedResidual<D>(ws, i, v, doppler_var, nullptr);
      chi2 += rho * rho;
    }
    return chi2;
  };
  Vec<D> v = fit.v;
  double chi2 = cost(v);
  Mat<D> JtJ;
  const auto linearize = [&](const Vec<D>& at, Vec<D>* Jt_rho) {
    JtJ.setZero();
    Jt_rho->setZero();
    for (std::size_t i = 0; i < ws.size(); ++i) {
      if (!mask[i]) continue;
      Vec<D> j;
      const double rho = WhitenedResidual<D>(ws, i, at, doppler_var, &j);
      JtJ.noalias() += j * j.transpose();
      *Jt_rho += rho * j;
    }
  };
  for (int iteration = 0; iteration < max_iterations; ++iteration) {
    Vec<D> Jt_rho;
    linearize(v, &Jt_rho);
    Vec<D> step = -JtJ.ldlt().solve(Jt_rho);
    bool improved = false;
    for (int halving = 0; halving < 8 && !improved; ++halving, step *= 0.5) {
      const double candidate = cost(v + step);
      if (candidate < chi2) {
        v += step;
        chi2 = candidate;
        improved = true;
      }
    }
    if (!improved || step.norm() < 1e-9) break;
  }
  Vec<D> Jt_rho;
  linearize(v, &Jt_rho);
  fit.v = v;
  fit.covariance = (chi2 / static_cast<double>(n - D)) * JtJ.inverse();
  double ete = 0.0;
  for (std::size_t i = 0; i < ws.size(); ++i) {
    if (!mask[i]) continue;
    const double e = ws.y_unwrapped[i] - Direction<D>(ws, i).dot(v);
    ete += e * e;
  }
  fit.residual_sigma_mps = std::sqrt(ete / static_cast<double>(n - D));
  return fit;
}

template <int D>
void Publish(const Fit<D>& fit, EgoVelocityResult* result) {
  result->v_r_mps.setZero();
  result->covariance_v_r.setZero();
  result->v_r_mps.head<D>() = fit.v;
  result->covariance_v_r.topLeftCorner<D, D>() = fit.covariance;
  result->residual_sigma_mps = fit.residual_sigma_mps;
}

/// The mask of the final set, in frame order.
void PublishMask(const Workspace& ws, const std::vector<std::uint8_t>& set,
                 EgoVelocityResult* result) {
  std::fill(result->inlier_mask.begin(), result->inlier_mask.end(), std::uint8_t{0});
  std::size_t count = 0;
  std::size_t unwrapped = 0;
  for (std::size_t i = 0; i < ws.size(); ++i) {
    if (!set[i]) continue;
    result->inlier_mask[ws.index[i]] = 1;
    ++count;
    if (ws.y_unwrapped[i] != ws.y[i]) ++unwrapped;
  }
  result->inlier_count = count;
  result->unwrapped_count = unwrapped;
}

/// Iterations for success probability p at inlier ratio w with d-point samples.
int AdaptiveIterations(double p, double w, int d, int max_iterations) {
  const double all_inliers = std::pow(w, d);
  if (all_inliers >= 1.0) return 0;
  if (all_inliers <= 0.0) return max_iterations;
  const double needed = std::ceil(std::log(1.0 - p) / std::log1p(-all_inliers));
  return needed >= static_cast<double>(max_iterations) ? max_iterations : static_cast<int>(needed);
}

}  // namespace

EgoVelocityEstimator::EgoVelocityEstimator(const EgoVelocityOptions& options) : options_(options) {
  assert(options_.IsValid(nullptr));
}

EgoVelocityResult EgoVelocityEstimator::Estimate(const RadarFrame& frame) {
  EgoVelocityResult result;
  Estimate(frame, &result);
  return result;
}

void EgoVelocityEstimator::Estimate(const RadarFrame& frame, EgoVelocityResult* result) {
  assert(result != nullptr);
  assert(frame.points.size() <= std::numeric_limits<std::uint32_t>::max());
  frame_stamp_ = frame.stamp;
  result->status = EgoVelocityStatus::kTooFewPoints;
  result->v_r_mps.setZero();
  result->covariance_v_r.setZero();
  result->point_count = frame.points.size();
  result->gated_count = 0;
  result->inlier_count = 0;
  result->inlier_mask.assign(frame.points.size(), 0);
  result->iterations = 0;
  result->residual_sigma_mps = 0.0;
  result->direction_spread = 0.0;
  result->unwrapped_count = 0;
  result->used_prior = false;

  bool planar = options_.model == EgoVelocityModel::kPlanar;
  if (options_.model == EgoVelocityModel::kAuto) {
    planar =
        !frame.points.empty() && std::all_of(frame.points.begin(), frame.points.end(),
                                             [](const RadarPoint& p) { return p.z_m == 0.0F; });
  }
  result->planar = planar;
  Gate(frame, planar);
  result->gated_count = ws_.size();
  if (ws_.size() < options_.min_inliers) return;
  if (planar) {
    EstimateIn<2>(result);
  } else {
    EstimateIn<3>(result);
  }
  if (HasEstimate(result->status)) prior_ = Prior{frame.stamp, result->v_r_mps};
}

void EgoVelocityEstimator::Gate(const RadarFrame& frame, bool planar) {
  ws_.clear();
  const bool snr_present = std::any_of(frame.points.begin(), frame.points.end(),
                                       [](const RadarPoint& p) { return p.snr_db != 0.0F; });
  const double pi = std::numbers::pi;
  const bool azimuth_gate = options_.min_azimuth_rad > -pi || options_.max_azimuth_rad < pi;
  const bool elevation_gate =
      options_.min_elevation_rad > -0.5 * pi || options_.max_elevation_rad < 0.5 * pi;
  const double sigma_az = options_.azimuth_sigma_rad;
  const double sigma_el = planar ? 0.0 : options_.elevation_sigma_rad;
  for (std::size_t k = 0; k < frame.points.size(); ++k) {
    const RadarPoint& p = frame.points[k];
    const double x = static_cast<double>(p.x_m);
    const double y = static_cast<double>(p.y_m);
    const double z = static_cast<double>(p.z_m);
    const double doppler = static_cast<double>(p.doppler_mps);
    if (!(std::isfinite(x) && std::isfinite(y) && std::isfinite(z) && std::isfinite(doppler))) {
      continue;
    }
    const double range = std::sqrt(x * x + y * y + z * z);
    if (range < options_.min_range_m || range > options_.max_range_m || !(range > 0.0)) continue;
    if (azimuth_gate) {
      const double azimuth = std::atan2(x, y);
      if (azimuth < options_.min_azimuth_rad || azimuth > options_.max_azimuth_rad) continue;
    }
    if (elevation_gate) {
      const double elevation = std::asin(std::clamp(z / range, -1.0, 1.0));
      if (elevation < options_.min_elevation_rad || elevation > options_.max_elevation_rad) {
        continue;
      }
    }
    if (snr_present && !(static_cast<double>(p.snr_db) >= options_.min_snr_db)) continue;
    // The direction: in planar mode the horizontal one, z being unmeasured.
    const double horizontal = std::sqrt(x * x + y * y);
    if (planar && !(horizontal > 0.0)) continue;
    const double norm = planar ? horizontal : range;
    const double ux = x / norm;
    const double uy = y / norm;
    const double uz = planar ? 0.0 : z / norm;
    // The angle noise's gradients, scaled by the angle sigmas (direction_noise.hpp).
    const DirectionGradients g = DirectionGradientsOf(Eigen::Vector3d(ux, uy, uz));
    ws_.index.push_back(static_cast<std::uint32_t>(k));
    ws_.ux.push_back(ux);
    ws_.uy.push_back(uy);
    ws_.uz.push_back(uz);
    ws_.y.push_back(-doppler);
    ws_.gax.push_back(sigma_az * g.azimuth.x());
    ws_.gay.push_back(sigma_az * g.azimuth.y());
    ws_.gaz.push_back(sigma_az * g.azimuth.z());
    ws_.gex.push_back(sigma_el * g.elevation.x());
    ws_.gey.push_back(sigma_el * g.elevation.y());
    ws_.gez.push_back(sigma_el * g.elevation.z());
  }
  ws_.y_unwrapped.assign(ws_.y.begin(), ws_.y.end());
  ws_.inlier.assign(ws_.size(), 0);
  ws_.candidate.assign(ws_.size(), 0);
  ws_.abs_y.resize(ws_.size());
}

template <int D>
void EgoVelocityEstimator::EstimateIn(EgoVelocityResult* result) {
  const std::size_t n = ws_.size();
  const double n_d = static_cast<double>(n);
  const std::size_t least_inliers = std::max<std::size_t>(options_.min_inliers, D + 1);
  // Acceptance of a set, in the order of the status words; the fit itself gates conditioning.
  const auto count_status = [&](std::size_t count) {
    if (count < least_inliers) return EgoVelocityStatus::kTooFewInliers;
    if (static_cast<double>(count) < options_.min_inlier_ratio * n_d) {
      return EgoVelocityStatus::kLowInlierRatio;
    }
    return EgoVelocityStatus::kOk;
  };

  // Zero velocity (reve): more than half of the gated points below the threshold, i.e. the upper
  // median |doppler|. The moving-radar pipeline still runs, so that the standstill covariance can
  // account for what the Dopplers say (see the end of this function).
  const double zero_threshold = options_.zero_velocity_threshold_mps;
  std::size_t below = 0;
  for (std::size_t i = 0; i < n; ++i) below += std::abs(ws_.y[i]) < zero_threshold ? 1U : 0U;
  const bool standstill = 2 * below > n;

  const double doppler_var = options_.doppler_sigma_mps * options_.doppler_sigma_mps;
  const double k2 = options_.inlier_threshold_sigmas * options_.inlier_threshold_sigmas;
  const bool unwrap = options_.doppler_ambiguity_mps > 0.0;
  const double span = 2.0 * options_.doppler_ambiguity_mps;
  const int max_folds = options_.max_unwrap_folds;

  std::optional<Vec<D>> prior_v;
  if (unwrap && prior_ &&
      std::chrono::abs(frame_stamp_ - prior_->stamp) <= options_.prior_max_age) {
    prior_v = prior_->v_r_mps.head<D>();
  }
  const InlierTest test{doppler_var, k2, span, static_cast<double>(max_folds)};
  // RANSAC scores with one threshold per frame: the angle-noise spread of a typical static point
  // at the frame's speed scale. A per-point threshold built from the hypothesis itself would let
  // a wild hypothesis (a huge velocity along a weakly observed axis) widen its own inlier band.
  // The speed scale is the upper quartile of |doppler|: below |v_r|, near it when some points
  // lie along the motion, and robust to the fastest moving objects.
  const std::size_t quartile = (3 * n) / 4;
  for (std::size_t i = 0; i < n; ++i) ws_.abs_y[i] = std::abs(ws_.y[i]);
  std::nth_element(ws_.abs_y.begin(), ws_.abs_y.begin() + static_cast<std::ptrdiff_t>(quartile),
                   ws_.abs_y.end());
  // Wrapped Dopplers say nothing of the speed: the prior's speed, or without one v_max (a sensor
  // is configured with v_max near the speeds it is meant for).
  double speed_scale = ws_.abs_y[quartile];
  if (unwrap) speed_scale = prior_v ? prior_v->norm() : options_.doppler_ambiguity_mps;
  const double angle_sigma = std::max(options_.azimuth_sigma_rad, options_.elevation_sigma_rad);
  const double ransac_threshold2 =
      k2 * (doppler_var + angle_sigma * angle_sigma * speed_scale * speed_scale);
  const auto score = [&](const Vec<D>& v) {
    return unwrap ? Score<D, true, false, false>(ws_, v, test, ransac_threshold2)
                  : Score<D, false, false, false>(ws_, v, test, ransac_threshold2);
  };
  const auto mark = [&](const Vec<D>& v) {
    return unwrap ? Score<D, true, true, true>(ws_, v, test, 0.0)
                  : Score<D, false, true, true>(ws_, v, test, 0.0);
  };
  const auto fit_set = [&](std::size_t count) {
    return options_.fit == EgoVelocityFit::kOrthogonalDistance
               ? FitOrthogonalDistance<D>(ws_, ws_.inlier, count, options_.min_direction_spread,
                                          doppler_var, options_.odr_max_iterations)
               : FitLeastSquares<D>(ws_, ws_.inlier, count, options_.min_direction_spread);
  };

  // RANSAC: with a prior, once with the prior's folds into prior_attempt_, then always without
  // into *result; the attempt with more inliers wins (the prior's on a tie), whatever its status,
  // so a wrong prior cannot lock the folds of the frames after it, and a weakly conditioned true
  // model is reported as such rather than replaced by a better conditioned wrong fold pattern.
  const int n_combinations = [&] {
    int combinations = 1;
    for (int k = 0; k < D; ++k) combinations *= 2 * max_folds + 1;
    return combinations;
  }();
  for (int attempt = 0; attempt < 2; ++attempt) {
    const bool with_prior = prior_v.has_value() && attempt == 0;
    if (attempt == 0 && !prior_v) continue;
    EgoVelocityResult* out = result;
    if (with_prior) {
      prior_attempt_ = *result;
      out = &prior_attempt_;
    }
    SampleGenerator generator(options_.ransac_seed);
    const auto n32 = static_cast<std::uint32_t>(n);
    std::size_t best_count = 0;
    Vec<D> best_v = Vec<D>::Zero();
    bool any_sample = false;
    int needed = options_.ransac_max_iterations;
    int iteration = 0;
    for (; iteration < options_.ransac_max_iterations; ++iteration) {
      if (iteration >= options_.ransac_min_iterations && iteration >= needed) break;
      std::array<std::uint32_t, D> sample;
      for (int k = 0; k < D; ++k) {
        std::uint32_t candidate;
        do {
          candidate = generator.Index(n32);
        } while (std::find(sample.begin(), sample.begin() + k, candidate) != sample.begin() + k);
        sample[static_cast<std::size_t>(k)] = candidate;
      }
      Mat<D> A;
      Vec<D> b;
      for (int k = 0; k < D; ++k) {
        const std::size_t i = sample[static_cast<std::size_t>(k)];
        A.row(k) = Direction<D>(ws_, i).transpose();
        b[k] = ws_.y[i];
      }
      if (!(std::abs(A.determinant()) >= kMinSampleDeterminant)) continue;
      any_sample = true;
      const Mat<D> A_inv = A.inverse();
      const auto consider = [&](const Vec<D>& v) {
        const std::size_t count = score(v);
        if (count <= best_count) return;
        best_count = count;
        best_v = v;
        needed =
            AdaptiveIterations(options_.ransac_success_probability,
                               static_cast<double>(count) / n_d, D, options_.ransac_max_iterations);
      };
      if (!unwrap) {
        consider(A_inv * b);
      } else if (with_prior) {
        const Vec<D> predicted = A * *prior_v;
        Vec<D> folded = b;
        for (int k = 0; k < D; ++k) {
          folded[k] +=
              span * std::clamp(std::nearbyint((predicted[k] - b[k]) / span),
                                -static_cast<double>(max_folds), static_cast<double>(max_folds));
        }
        consider(A_inv * folded);
      } else {
        // Every fold combination of the sample: combination c has fold digit (c / (2K+1)^k)
        // mod (2K+1) - K for sample point k.
        const Vec<D> v0 = A_inv * b;
        for (int c = 0; c < n_combinations; ++c) {
          Vec<D> folds;
          int rest = c;
          for (int k = 0; k < D; ++k) {
            folds[k] = static_cast<double>(rest % (2 * max_folds + 1) - max_folds);
            rest /= 2 * max_folds + 1;
          }
          consider(v0 + span * (A_inv * folds));
        }
      }
    }
    out->iterations += iteration;
    out->used_prior = with_prior;
    if (!any_sample) {
      out->status = EgoVelocityStatus::kIllConditioned;
      continue;
    }

    // Refinement: fit the inliers of the model, re-select, until the set is stable.
    std::size_t count = mark(best_v);
    ws_.inlier.swap(ws_.candidate);
    Fit<D> fit;
    for (int refinement = 0;; ++refinement) {
      // The ratio is judged on the refined set: a RANSAC set contaminated by an outlier that
      // pulls the model may have lost static points that the refit wins back.
      if (count < least_inliers) {
        out->status = EgoVelocityStatus::kTooFewInliers;
        break;
      }
      out->status = EgoVelocityStatus::kOk;
      fit = fit_set(count);
      out->direction_spread = fit.direction_spread;
      if (!fit.well_conditioned) {
        out->status = EgoVelocityStatus::kIllConditioned;
        break;
      }
      if (refinement + 1 >= options_.refinement_iterations) break;
      const std::size_t next_count = mark(fit.v);
      if (ws_.candidate == ws_.inlier) break;
      ws_.inlier.swap(ws_.candidate);
      count = next_count;
    }
    // y_unwrapped now holds the folds of the last model scored; an inlier of two successive
    // models has the same fold under both (its residual is far below v_max), so the unwrapped
    // count describes the published set.
    PublishMask(ws_, ws_.inlier, out);
    if (out->status == EgoVelocityStatus::kOk) out->status = count_status(count);
    if (out->status != EgoVelocityStatus::kOk) continue;
    if (standstill) {
      // Report 0 instead of the fit v_hat: the mean square error of that is the fit's covariance
      // plus v_hat v_hat^T, which stays honest when the radar creeps along a weakly observed
      // axis (vertical motion seen through +-20 deg of elevation keeps every Doppler small).
      // A sensor at rest may report the zero Doppler bin exactly, hence the least sigma.
      const double min_sigma = options_.zero_velocity_min_sigma_mps;
      if (fit.residual_sigma_mps < min_sigma) {
        fit.covariance = (min_sigma * min_sigma) * fit.normal_inverse;
        fit.residual_sigma_mps = min_sigma;
      }
      fit.covariance += fit.v * fit.v.transpose();
      fit.v.setZero();
      out->status = EgoVelocityStatus::kZero;
    }
    Publish(fit, out);
  }
  if (prior_v && prior_attempt_.inlier_count >= result->inlier_count) {
    const int iterations = result->iterations;
    *result = prior_attempt_;
    result->iterations += iterations;
  } else if (prior_v) {
    result->iterations += prior_attempt_.iterations;
  }
}

}  // namespace radcal::radar
