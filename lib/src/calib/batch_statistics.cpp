// What the batch problem says at its solution: the residuals, and the information and covariance
// of the calibration with the trajectory marginalised out.
#include <Eigen/Eigenvalues>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <cmath>
#include <vector>

#include "batch_problem.hpp"
#include "radcal/calib/residual_doppler.hpp"
#include "radcal/calib/residual_ego_velocity.hpp"

namespace radcal::calib::batch {
namespace {

// Below this ratio of the smallest to the largest eigenvalue the information is treated as rank
// deficient (ceres::Covariance::Options::min_reciprocal_condition_number's default).
constexpr double kMinReciprocalConditionNumber = 1e-14;

// Sums of squared residuals and their counts.
struct SquaredSum {
  double sum = 0.0;
  std::size_t count = 0;

  void Add(double squared, std::size_t n) {
    sum += squared;
    count += n;
  }
  /// The root mean square, or `empty` without residuals.
  double Rms(double empty) const {
    return count > 0 ? std::sqrt(sum / static_cast<double>(count)) : empty;
  }
};

// The radar residuals at the solution: whitened and raw, and the detections beyond 3 sigma.
void RadarStatistics(const BatchProblem& batch, ResidualStatistics* statistics) {
  SquaredSum whitened, raw;
  const double* q_cr = batch.q_cr.data();
  const double* t_cr = batch.t_cr.data();
  for (const RadarBlock& block : batch.radar_blocks) {
    CameraMotion<double> motion;
    if (batch.options.radar_residual == RadarResidualKind::kEgoVelocity) {
      const auto* cost = static_cast<const RadarSpanCostFunction<EgoVelocityResidual>*>(block.cost);
      if (!cost->Motion(block.parameters.data(), &motion)) continue;
      const Eigen::Vector3d e =
          PredictRadarVelocity(q_cr, t_cr, block.scale, motion) - cost->model().v_r_mps;
      whitened.Add((cost->model().sqrt_information * e).squaredNorm(), 3);
      raw.Add(e.squaredNorm(), 3);
    } else {
      const auto* cost = static_cast<const RadarSpanCostFunction<DopplerResidual>*>(block.cost);
      if (!cost->Motion(block.parameters.data(), &motion)) continue;
      const DopplerResidual& model = cost->model();
      const Eigen::VectorXd e =
          model.RawResiduals(PredictRadarVelocity(q_cr, t_cr, block.scale, motion));
      const std::size_t n = static_cast<std::size_t>(e.size());
      raw.Add(e.squaredNorm(), n);
      whitened.Add(e.squaredNorm() / (model.sigma_mps * model.sigma_mps), n);
      statistics->radar_detections_beyond_3_sigma +=
          static_cast<std::size_t>((e.array().abs() > 3.0 * model.sigma_mps).count());
    }
  }
  statistics->radar_whitened_rms = whitened.Rms(statistics->radar_whitened_rms);
  statistics->radar_rms_mps = raw.Rms(statistics->radar_rms_mps);
}

// The camera residuals at the solution, unwhitened: rotation [rad] and position [camera units].
void CameraStatistics(const BatchProblem& batch, ResidualStatistics* statistics) {
  SquaredSum rotation, position;
  for (const CameraBlock& block : batch.camera_blocks) {
    Eigen::Matrix<double, 6, 1> r = Eigen::Matrix<double, 6, 1>::Zero();
    if (!block.cost->Evaluate(block.parameters.data(), r.data(), nullptr)) continue;
    switch (block.kind) {
      case CameraBlock::Kind::kRotation:
        rotation.Add(r.head<3>().squaredNorm() * block.sigma * block.sigma, 1);
        break;
      case CameraBlock::Kind::kPosition:
        position.Add(r.head<3>().squaredNorm() * block.sigma * block.sigma, 1);
        break;
      case CameraBlock::Kind::kPose: {
        const Eigen::Matrix<double, 6, 1> e = block.unwhiten * r;
        rotation.Add(e.head<3>().squaredNorm(), 1);
        position.Add(e.tail<3>().squaredNorm(), 1);
        break;
      }
    }
  }
  statistics->camera_rotation_rms_rad = rotation.Rms(statistics->camera_rotation_rms_rad);
  statistics->camera_position_rms = position.Rms(statistics->camera_position_rms);
}

// H_cc - H_ck H_kk^-1 H_kc from the Jacobian at the solution; false if H_kk is singular.
bool MarginalInformation(ceres::Problem& problem, const std::vector<double*>& knot_blocks,
                         const std::vector<double*>& calib_blocks, Eigen::MatrixXd* information) {
  ceres::Problem::EvaluateOptions evaluate;
  evaluate.parameter_blocks = knot_blocks;
  evaluate.parameter_blocks.insert(evaluate.parameter_blocks.end(), calib_blocks.begin(),
                                   calib_blocks.end());
  evaluate.num_threads = 1;
  ceres::CRSMatrix crs;
  if (!problem.Evaluate(evaluate, nullptr, nullptr, nullptr, &crs)) return false;
  int calib_size = 0;
  for (double* block : calib_blocks) calib_size += problem.ParameterBlockTangentSize(block);
  const int knot_size = crs.num_cols - calib_size;

  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(crs.values.size());
  for (int r = 0; r < crs.num_rows; ++r) {
    for (int k = crs.rows[static_cast<std::size_t>(r)];
         k < crs.rows[static_cast<std::size_t>(r) + 1]; ++k) {
      const std::size_t kk = static_cast<std::size_t>(k);
      triplets.emplace_back(r, crs.cols[kk], crs.values[kk]);
    }
  }
  Eigen::SparseMatrix<double> J(crs.num_rows, crs.num_cols);
  J.setFromTriplets(triplets.begin(), triplets.end());
  // Not .pruned(): that switches Eigen to its pruning product, which took 0.3 s of a 60 s window's
  // 1 s; the explicit zeros the conservative product keeps cost the factorisation nothing.
  const Eigen::SparseMatrix<double> H = J.transpose() * J;
  const Eigen::SparseMatrix<double> H_kk = H.topLeftCorner(knot_size, knot_size);
  const Eigen::MatrixXd H_kc = Eigen::MatrixXd(H.topRightCorner(knot_size, calib_size));
  const Eigen::MatrixXd H_cc = Eigen::MatrixXd(H.bottomRightCorner(calib_size, calib_size));
  const Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(H_kk);
  if (ldlt.info() != Eigen::Success) return false;
  const Eigen::MatrixXd X = ldlt.solve(H_kc);
  if (ldlt.info() != Eigen::Success || !X.allFinite()) return false;
  *information = H_cc - H_kc.transpose() * X;
  *information = (0.5 * (*information + information->transpose())).eval();
  return true;
}

// The information of the calibration blocks, solved with the held directions of `prior` left out
// of their tangents (held_direction_manifold.hpp), in the coordinates of parameter_names: the free
// part through the bases of the held planes, and each held direction with the prior's information
// alone. What the data seemed to say along a held direction, and its coupling to the rest, is
// dropped: it is the fit of the noise that holding the direction avoids.
Eigen::MatrixXd WithHeldDirections(const Eigen::MatrixXd& reduced, const ExtrinsicPrior& prior) {
  const Eigen::Index rotation = prior.hold_rotation_about ? 2 : 3;
  const Eigen::Index translation = prior.hold_translation_along ? 2 : 3;
  const Eigen::Index rest = reduced.rows() - rotation - translation;
  Eigen::MatrixXd basis = Eigen::MatrixXd::Zero(6 + rest, reduced.rows());
  if (prior.hold_rotation_about) {
    basis.block<3, 2>(0, 0) = OrthogonalPlaneBasis(*prior.hold_rotation_about);
  } else {
    basis.block<3, 3>(0, 0).setIdentity();
  }
  if (prior.hold_translation_along) {
    basis.block<3, 2>(3, rotation) = OrthogonalPlaneBasis(*prior.hold_translation_along);
  } else {
    basis.block<3, 3>(3, rotation).setIdentity();
  }
  basis.bottomRightCorner(rest, rest).setIdentity();
  Eigen::MatrixXd full = basis * reduced * basis.transpose();
  if (const auto& a = prior.hold_rotation_about) {
    full.block<3, 3>(0, 0) +=
        *a * a->transpose() / (prior.rotation_sigma_rad * prior.rotation_sigma_rad);
  }
  if (const auto& a = prior.hold_translation_along) {
    full.block<3, 3>(3, 3) +=
        *a * a->transpose() / (prior.translation_sigma_m * prior.translation_sigma_m);
  }
  return full;
}

}  // namespace

ResidualStatistics ComputeResidualStatistics(const BatchProblem& batch) {
  ResidualStatistics statistics;
  RadarStatistics(batch, &statistics);
  CameraStatistics(batch, &statistics);
  return statistics;
}

std::optional<Eigen::MatrixXd> CalibrationInformation(BatchProblem* batch) {
  Eigen::MatrixXd information;
  if (!MarginalInformation(batch->problem, batch->KnotBlocks(),
                           batch->CalibrationBlocks(batch->options.metric), &information)) {
    return std::nullopt;
  }
  if (batch->held != nullptr) information = WithHeldDirections(information, *batch->held);
  return information;
}

std::optional<Covariance> InvertInformation(const Eigen::MatrixXd& information) {
  // The Schur complement of CalibrationInformation is exactly the inverse of the calibration
  // block of (J^T J)^-1, so the marginal covariance costs one small dense inverse instead of a
  // second factorisation of the whole problem as ceres::Covariance would do.
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(information);
  const double largest = eigen.eigenvalues().maxCoeff();
  if (eigen.info() != Eigen::Success || !(largest > 0.0) ||
      !(eigen.eigenvalues().minCoeff() > kMinReciprocalConditionNumber * largest)) {
    return std::nullopt;
  }
  Covariance result;
  result.covariance = eigen.eigenvectors() * eigen.eigenvalues().cwiseInverse().asDiagonal() *
                      eigen.eigenvectors().transpose();
  result.covariance = (0.5 * (result.covariance + result.covariance.transpose())).eval();
  result.stddev = result.covariance.diagonal().cwiseMax(0.0).cwiseSqrt();
  return result;
}

}  // namespace radcal::calib::batch
