// EgoVelocityStatus: why a radar frame did or did not give an ego-velocity.
//
// A calibration that weights each frame by its covariance must never be fed a frame whose estimate
// is a guess, and a user looking at a CSV of estimates must see at once why a frame is missing. So
// every frame ends in exactly one status, and each way of failing has its own word. The words are
// part of the file formats (the `status` column of `radcal ego-velocity`): they never change.
//
//   ok                 a moving radar, estimated from the RANSAC inliers
//   zero               a standstill: most Dopplers are below the zero-velocity threshold
//   too_few_points     fewer points pass the gates than the least number of inliers
//   too_few_inliers    the best model is supported by fewer than the least number of inliers
//   low_inlier_ratio   the best model explains too small a share of the gated points, so the
//                      "static world" may be a moving object (a truck filling the view)
//   ill_conditioned    the inlier directions do not span the velocity space (all points along one
//                      line of sight, or all in one plane in 3-D), so some velocity component is
//                      not observed; also when no RANSAC sample had three independent directions
#pragma once

#include <optional>
#include <string_view>

namespace radcal::radar {

enum class EgoVelocityStatus {
  kOk,
  kZero,
  kTooFewPoints,
  kTooFewInliers,
  kLowInlierRatio,
  kIllConditioned,
};

/// The status word: "ok", "zero", "too_few_points", "too_few_inliers", "low_inlier_ratio",
/// "ill_conditioned".
const char* ToString(EgoVelocityStatus status);

/// The inverse of ToString; nullopt for any other text.
std::optional<EgoVelocityStatus> EgoVelocityStatusFromString(std::string_view text);

/// True for the two statuses that carry an estimate with a covariance (ok and zero).
constexpr bool HasEstimate(EgoVelocityStatus status) {
  return status == EgoVelocityStatus::kOk || status == EgoVelocityStatus::kZero;
}

}  // namespace radcal::radar
