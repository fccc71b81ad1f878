#include "radcal/online/drift_detector.hpp"

#include <Eigen/Cholesky>
#include <cassert>
#include <cmath>

#include "format.hpp"
#include "radcal/core/result.hpp"
#include "radcal/online/chi_square.hpp"

namespace radcal::online {
namespace {

using internal::Format;

constexpr double kRadToDeg = 57.29577951308232;

bool NonNegativeFinite(double value) {
  return std::isfinite(value) && value >= 0.0;
}

}  // namespace

bool DriftDetectorOptions::IsValid(std::string* error) const {
  if (!(significance > 0.0 && significance < 1.0)) {
    return Fail(error, "drift: significance must be in (0, 1)");
  }
  if (!NonNegativeFinite(min_rotation_rad) || !NonNegativeFinite(min_translation_m) ||
      !NonNegativeFinite(min_time_offset_s)) {
    return Fail(error, "drift: the magnitude floors must be finite and >= 0");
  }
  if (confirmations < 1) return Fail(error, "drift: confirmations must be >= 1");
  return true;
}

std::string DriftDetectorOptions::Describe() const {
  return Format(
      "drift: significance %.4f, floors rotation %.3f deg, translation %.1f mm, time offset "
      "%.2f ms, %d confirming windows",
      significance, min_rotation_rad * kRadToDeg, min_translation_m * 1e3, min_time_offset_s * 1e3,
      confirmations);
}

std::string DriftTest::Describe() const {
  return Format("chi2 %.2f %s %.2f (%d dof), |rot| %.3f deg, |t| %.1f mm, |tau| %.2f ms: %s",
                chi_square, significant ? ">" : "<=", threshold, degrees_of_freedom,
                rotation_rad * kRadToDeg, translation_m * 1e3, time_offset_s * 1e3,
                differs         ? "differs"
                : significant   ? "significant but below every floor"
                : exceeds_floor ? "above a floor but within the noise"
                                : "consistent");
}

const char* ToString(DriftDecision decision) {
  switch (decision) {
    case DriftDecision::kConsistent:
      return "consistent";
    case DriftDecision::kCleared:
      return "cleared";
    case DriftDecision::kSuspected:
      return "suspected";
    case DriftDecision::kConfirmed:
      return "confirmed";
  }
  return "unknown";
}

DriftDetector::DriftDetector(const DriftDetectorOptions& options) : options_(options) {
  [[maybe_unused]] std::string error;
  assert(options_.IsValid(&error));
}

DriftTest DriftDetector::Compare(const CalibrationEstimate& estimate,
                                 const CalibrationEstimate& reference) const {
  DriftTest test;
  const TangentBasis S = CommonSubspace(estimate.identified_basis, reference.identified_basis);
  test.degrees_of_freedom = static_cast<int>(S.cols());
  if (S.cols() == 0) return test;
  const Tangent d = Minus(estimate, reference);
  const Eigen::VectorXd d_S = S.transpose() * d;
  const Eigen::MatrixXd P_S = S.transpose() * (estimate.covariance + reference.covariance) * S;
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(P_S);
  test.chi_square = d_S.dot(ldlt.solve(d_S));
  test.threshold = ChiSquareQuantile(options_.significance, test.degrees_of_freedom);
  const Tangent projected = S * d_S;
  test.rotation_rad = projected.head<3>().norm();
  test.translation_m = projected.segment<3>(3).norm();
  test.time_offset_s = std::abs(projected[6]);
  // A covariance that is not positive definite on S gives no finite chi2: it cannot show a change.
  test.significant = std::isfinite(test.chi_square) && test.chi_square > test.threshold;
  test.exceeds_floor = test.rotation_rad > options_.min_rotation_rad ||
                       test.translation_m > options_.min_translation_m ||
                       test.time_offset_s > options_.min_time_offset_s;
  test.differs = test.significant && test.exceeds_floor;
  return test;
}

DriftUpdate DriftDetector::Update(const CalibrationEstimate& window,
                                  const CalibrationEstimate& reference) {
  DriftUpdate update;
  update.test = Compare(window, reference);
  if (!update.test.differs) {
    update.decision = suspects_ > 0 ? DriftDecision::kCleared : DriftDecision::kConsistent;
    Reset();
    return update;
  }
  if (suspects_ > 0 && !Compare(window, candidate_.estimate()).differs) {
    candidate_.Add(window);
    ++suspects_;
  } else {
    // The first suspect, or one that disagrees with the earlier ones: a new suspicion.
    candidate_ = CalibrationFusion(window);
    suspects_ = 1;
  }
  update.suspects = suspects_;
  update.decision =
      suspects_ >= options_.confirmations ? DriftDecision::kConfirmed : DriftDecision::kSuspected;
  return update;
}

void DriftDetector::Reset() {
  candidate_ = CalibrationFusion();
  suspects_ = 0;
}

void DriftDetector::Resume(const CalibrationEstimate& candidate, int suspects) {
  assert(suspects >= 1);
  candidate_ = CalibrationFusion(candidate);
  suspects_ = suspects;
}

}  // namespace radcal::online
