#include "radcal/online/acceptance_gate.hpp"

#include <cassert>
#include <cmath>
#include <string>
#include <utility>

#include "format.hpp"
#include "radcal/core/result.hpp"
#include "radcal/online/calibration_estimate.hpp"

namespace radcal::online {
namespace {

using internal::Format;

constexpr double kRadToDeg = 57.29577951308232;

bool PositiveFinite(double value) {
  return std::isfinite(value) && value > 0.0;
}

Verdict Reject(RejectionReason reason, std::string message) {
  return Verdict{false, reason, std::move(message)};
}

}  // namespace

bool AcceptanceGateOptions::IsValid(std::string* error) const {
  if (!PositiveFinite(max_rotation_stddev_rad) || !PositiveFinite(max_translation_stddev_m) ||
      !PositiveFinite(max_time_offset_stddev_s)) {
    return Fail(error, "gate: the stddev limits must be positive and finite");
  }
  if (!std::isfinite(min_radar_whitened_rms) || !std::isfinite(max_radar_whitened_rms) ||
      min_radar_whitened_rms < 0.0 || min_radar_whitened_rms >= max_radar_whitened_rms) {
    return Fail(error, "gate: the whitened residual range must be finite with 0 <= min < max");
  }
  return true;
}

std::string AcceptanceGateOptions::Describe() const {
  return Format(
      "gate: max stddev rotation %.3f deg, translation %.1f mm, time offset %.2f ms; whitened "
      "radar residual RMS in [%.2f, %.2f]",
      max_rotation_stddev_rad * kRadToDeg, max_translation_stddev_m * 1e3,
      max_time_offset_stddev_s * 1e3, min_radar_whitened_rms, max_radar_whitened_rms);
}

const char* ToString(RejectionReason reason) {
  switch (reason) {
    case RejectionReason::kNone:
      return "none";
    case RejectionReason::kFailed:
      return "failed";
    case RejectionReason::kDegenerate:
      return "degenerate";
    case RejectionReason::kNoCovariance:
      return "no_covariance";
    case RejectionReason::kStaticSceneRefused:
      return "static_scene_refused";
    case RejectionReason::kResidualTooLow:
      return "residual_too_low";
    case RejectionReason::kResidualTooHigh:
      return "residual_too_high";
    case RejectionReason::kRotationUncertain:
      return "rotation_uncertain";
    case RejectionReason::kTranslationUncertain:
      return "translation_uncertain";
    case RejectionReason::kTimeOffsetUncertain:
      return "time_offset_uncertain";
    case RejectionReason::kInvalidWindow:
      return "invalid_window";
    case RejectionReason::kRejectedByOperator:
      return "rejected_by_operator";
    case RejectionReason::kCount:
      break;
  }
  return "unknown";
}

AcceptanceGate::AcceptanceGate(const AcceptanceGateOptions& options) : options_(options) {
  [[maybe_unused]] std::string error;
  assert(options_.IsValid(&error));
}

Verdict AcceptanceGate::Evaluate(const calib::CalibrationReport& report) const {
  const calib::CalibrationResult& result = report.result;
  switch (result.status) {
    case calib::CalibrationStatus::kFailed:
      return Reject(RejectionReason::kFailed, "calibration failed: " + result.message);
    case calib::CalibrationStatus::kDegenerate:
      return Reject(RejectionReason::kDegenerate, "calibration degenerate: " + result.message);
    case calib::CalibrationStatus::kOk:
      break;
  }
  const Result<CalibrationEstimate> estimate = EstimateFromReport(report, Timestamp(), Timestamp());
  if (!estimate.ok()) return Reject(RejectionReason::kNoCovariance, estimate.error().message);
  if (report.static_scene_refused) {
    return Reject(RejectionReason::kStaticSceneRefused,
                  "the static-scene check refused the window: " + report.static_scene_message);
  }
  const double rms = result.residuals.radar_whitened_rms;
  if (!std::isfinite(rms) || rms > options_.max_radar_whitened_rms) {
    return Reject(RejectionReason::kResidualTooHigh,
                  Format("whitened radar residual RMS %.3f above %.3f: the data hold what the "
                         "model does not (moving scene, wrong time base, noise model)",
                         rms, options_.max_radar_whitened_rms));
  }
  if (rms < options_.min_radar_whitened_rms) {
    return Reject(RejectionReason::kResidualTooLow,
                  Format("whitened radar residual RMS %.3f below %.3f: the assumed radar noise is "
                         "too large for the covariance to be trusted",
                         rms, options_.min_radar_whitened_rms));
  }
  const Tangent sigma = estimate->IdentifiedStddev();
  const double rotation = sigma.head<3>().maxCoeff();
  const double translation = sigma.segment<3>(3).maxCoeff();
  const double time_offset = sigma[6];
  if (!(rotation <= options_.max_rotation_stddev_rad)) {
    return Reject(RejectionReason::kRotationUncertain,
                  Format("rotation stddev %.3f deg above %.3f deg", rotation * kRadToDeg,
                         options_.max_rotation_stddev_rad * kRadToDeg));
  }
  if (!(translation <= options_.max_translation_stddev_m)) {
    return Reject(RejectionReason::kTranslationUncertain,
                  Format("translation stddev %.1f mm above %.1f mm", translation * 1e3,
                         options_.max_translation_stddev_m * 1e3));
  }
  if (!(time_offset <= options_.max_time_offset_stddev_s)) {
    return Reject(RejectionReason::kTimeOffsetUncertain,
                  Format("time offset stddev %.2f ms above %.2f ms", time_offset * 1e3,
                         options_.max_time_offset_stddev_s * 1e3));
  }
  return Verdict{true, RejectionReason::kNone,
                 Format("accepted: stddev rotation %.3f deg, translation %.1f mm, time offset "
                        "%.2f ms, whitened radar residual RMS %.2f",
                        rotation * kRadToDeg, translation * 1e3, time_offset * 1e3, rms)};
}

}  // namespace radcal::online
