#include "radcal/online/calibration_estimate.hpp"

#include <Eigen/Cholesky>
#include <Eigen/SVD>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <utility>

#include "format.hpp"
#include "radcal/geometry/so3.hpp"

namespace radcal::online {
namespace {

constexpr double kRadToDeg = 57.29577951308232;

// The held directions of a window are unit vectors: their singular values are 1 or 0.
constexpr double kRankTolerance = 1e-6;

// Two directions closer than this angle count as the same (kSameDirectionDeg in the header).
const double kSameDirectionCosine = std::cos(kSameDirectionDeg * std::numbers::pi / 180.0);

using internal::Format;

}  // namespace

TangentMatrix CalibrationEstimate::Information() const {
  const TangentBasis& B = identified_basis;
  if (B.cols() == 0) return TangentMatrix::Zero();
  const Eigen::MatrixXd reduced = B.transpose() * covariance * B;
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(reduced);
  const Eigen::MatrixXd reduced_information =
      ldlt.solve(Eigen::MatrixXd::Identity(B.cols(), B.cols()));
  TangentMatrix information = B * reduced_information * B.transpose();
  return 0.5 * (information + information.transpose());
}

TangentMatrix CalibrationEstimate::IdentifiedCovariance() const {
  const TangentMatrix projector = identified_basis * identified_basis.transpose();
  TangentMatrix projected = projector * covariance * projector;
  return 0.5 * (projected + projected.transpose());
}

Tangent CalibrationEstimate::IdentifiedStddev() const {
  return IdentifiedCovariance().diagonal().cwiseMax(0.0).cwiseSqrt();
}

Tangent CalibrationEstimate::Stddev() const {
  return covariance.diagonal().cwiseMax(0.0).cwiseSqrt();
}

std::string CalibrationEstimate::Describe() const {
  const Eigen::Vector4d q = calib::CalibrationParameters{T_cr, 0.0, 1.0, {}}.QuaternionWxyz();
  const Tangent sigma = Stddev();
  std::string text = Format(
      "q_cr [w, x, y, z] = [%.5f, %.5f, %.5f, %.5f], t_cr = (%.4f, %.4f, %.4f) m, tau = %.2f ms",
      q[0], q[1], q[2], q[3], T_cr.t.x(), T_cr.t.y(), T_cr.t.z(), time_offset_s * 1e3);
  text += scale_estimated ? Format(", scale = %.4f +- %.4f", scale, std::sqrt(scale_variance))
                          : Format(", scale = %.4f (fixed)", scale);
  text += Format("; sigma rot (%.3f, %.3f, %.3f) deg, t (%.1f, %.1f, %.1f) mm, tau %.2f ms",
                 sigma[0] * kRadToDeg, sigma[1] * kRadToDeg, sigma[2] * kRadToDeg, sigma[3] * 1e3,
                 sigma[4] * 1e3, sigma[5] * 1e3, sigma[6] * 1e3);
  text += Format("; window [%.3f, %.3f] s", window_begin.seconds(), window_end.seconds());
  for (const calib::HeldDirection& held : held_directions) {
    text += Format(held.kind == calib::HeldDirection::Kind::kRotation
                       ? "; held: rotation about camera (%.2f, %.2f, %.2f)"
                       : "; held: translation along camera (%.2f, %.2f, %.2f)",
                   held.direction_c.x(), held.direction_c.y(), held.direction_c.z());
  }
  return text;
}

Tangent Minus(const CalibrationEstimate& a, const CalibrationEstimate& b) {
  Tangent d;
  d.head<3>() = geometry::LogSO3<double>(a.T_cr.R * b.T_cr.R.transpose());
  d.segment<3>(3) = a.T_cr.t - b.T_cr.t;
  d[6] = a.time_offset_s - b.time_offset_s;
  return d;
}

void PlusInPlace(const Tangent& delta, CalibrationEstimate* estimate) {
  estimate->T_cr.R = geometry::ExpSO3<double>(Eigen::Vector3d(delta.head<3>())) * estimate->T_cr.R;
  estimate->T_cr.t += delta.segment<3>(3);
  estimate->time_offset_s += delta[6];
}

TangentBasis IdentifiedBasis(const std::vector<calib::HeldDirection>& held) {
  if (held.empty()) return TangentMatrix::Identity();
  Eigen::MatrixXd directions =
      Eigen::MatrixXd::Zero(kTangentSize, static_cast<Eigen::Index>(held.size()));
  for (std::size_t i = 0; i < held.size(); ++i) {
    const Eigen::Index offset = held[i].kind == calib::HeldDirection::Kind::kRotation ? 0 : 3;
    directions.block<3, 1>(offset, static_cast<Eigen::Index>(i)) = held[i].direction_c.normalized();
  }
  // The left singular vectors beyond the rank of the held directions span their complement.
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(directions, Eigen::ComputeFullU);
  const Eigen::VectorXd& singular = svd.singularValues();
  Eigen::Index rank = 0;
  while (rank < singular.size() && singular[rank] > kRankTolerance) ++rank;
  return svd.matrixU().rightCols(kTangentSize - rank);
}

TangentBasis CommonSubspace(const TangentBasis& a, const TangentBasis& b) {
  if (a.cols() == 0 || b.cols() == 0) return TangentBasis(kTangentSize, 0);
  // The principal angles between the subspaces: cosines 1 are the shared directions.
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(a.transpose() * b, Eigen::ComputeFullU);
  const Eigen::VectorXd& cosines = svd.singularValues();
  Eigen::Index shared = 0;
  while (shared < cosines.size() && cosines[shared] > kSameDirectionCosine) ++shared;
  return a * svd.matrixU().leftCols(shared);
}

TangentBasis UnionSubspace(const TangentBasis& a, const TangentBasis& b) {
  if (a.cols() + b.cols() == 0) return TangentBasis(kTangentSize, 0);
  Eigen::MatrixXd both(kTangentSize, a.cols() + b.cols());
  both << a, b;
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(both, Eigen::ComputeFullU);
  const Eigen::VectorXd& singular = svd.singularValues();
  // A direction of b at angle theta from the span of a adds a singular value sqrt(1 - cos theta).
  const double threshold = std::sqrt(1.0 - kSameDirectionCosine);
  Eigen::Index rank = 0;
  while (rank < singular.size() && singular[rank] > threshold) ++rank;
  return svd.matrixU().leftCols(rank);
}

Result<CalibrationEstimate> EstimateFromReport(const calib::CalibrationReport& report,
                                               Timestamp window_begin, Timestamp window_end) {
  const calib::CalibrationResult& result = report.result;
  if (window_end < window_begin) {
    return Error{ErrorCode::kInvalidArgument, "the window ends before it begins"};
  }
  if (!result.ok()) {
    return Error{ErrorCode::kFailedPrecondition, std::string("the calibration is ") +
                                                     calib::ToString(result.status) + ": " +
                                                     result.message};
  }
  if (!result.has_covariance || result.covariance.rows() < kTangentSize ||
      result.covariance.rows() != result.covariance.cols() || !result.covariance.allFinite()) {
    return Error{ErrorCode::kFailedPrecondition,
                 "the calibration has no finite covariance of its 7 mounting parameters"};
  }
  CalibrationEstimate estimate;
  estimate.T_cr = result.parameters.T_cr;
  estimate.time_offset_s = result.parameters.time_offset_s;
  estimate.covariance = result.covariance.topLeftCorner<kTangentSize, kTangentSize>();
  estimate.covariance = (0.5 * (estimate.covariance + estimate.covariance.transpose())).eval();
  estimate.scale = result.parameters.scale;
  const Eigen::Index scales = result.covariance.rows() - kTangentSize;
  if (scales > 0) {
    // The latest segment (the last scale parameter, segments in time order) is the one the
    // egomotion source runs on now.
    estimate.scale_estimated = true;
    if (scales > 1 && !result.parameters.segment_scales.empty()) {
      estimate.scale = result.parameters.segment_scales.back().scale;
    }
    estimate.scale_variance =
        result.covariance(result.covariance.rows() - 1, result.covariance.cols() - 1);
  }
  estimate.window_begin = window_begin;
  estimate.window_end = window_end;
  estimate.held_directions = result.held_directions;
  estimate.identified_basis = IdentifiedBasis(result.held_directions);
  return estimate;
}

}  // namespace radcal::online
