// FiducialStatus: why a camera frame did or did not give a fiducial pose.
//
// A calibration weights every camera pose by its covariance, so a frame whose pose would be a
// guess must never reach it, and a user reading the summary of `radcal camera-poses` must see at
// once why a frame is missing. Every frame therefore ends in exactly one status, and each way of
// failing has its own word:
//
//   ok                   a pose with its covariance
//   invalid_image        the image is empty, not 8-bit gray or colour, or not the size of the
//                        camera model, so no detection was attempted
//   not_found            no target in view: the chessboard was not detected as a whole (absent,
//                        cut off by the image border, too blurred), or no AprilTag of the layout
//                        was decoded
//   too_few_points       the target was seen, but with fewer correspondences than the pose needs
//                        (PnpOptions::min_points), e.g. one tag of a layout that asks for two
//   pnp_failed           the correspondences give no pose: degenerate geometry, a solution behind
//                        the camera, or a singular information matrix
//   residual_too_large   a pose was found, but its reprojection RMS exceeds the gate: a wrong
//                        correspondence or a camera model that does not fit the lens
#pragma once

#include <optional>
#include <string_view>

namespace radcal::fiducial {

enum class FiducialStatus {
  kOk,
  kInvalidImage,
  kNotFound,
  kTooFewPoints,
  kPnpFailed,
  kResidualTooLarge,
};

/// The status word: "ok", "invalid_image", "not_found", "too_few_points", "pnp_failed",
/// "residual_too_large".
const char* ToString(FiducialStatus status);

/// The inverse of ToString; nullopt for any other text.
std::optional<FiducialStatus> FiducialStatusFromString(std::string_view text);

}  // namespace radcal::fiducial
