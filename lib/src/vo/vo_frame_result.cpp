#include "radcal/vo/vo_frame_result.hpp"

namespace radcal::vo {

const char* ToString(VoFrameStatus status) {
  switch (status) {
    case VoFrameStatus::kTracking:
      return "tracking";
    case VoFrameStatus::kInitialising:
      return "initialising";
    case VoFrameStatus::kLost:
      return "lost";
    case VoFrameStatus::kRejected:
      return "rejected";
  }
  return "unknown";
}

const char* ToString(VoFrameReason reason) {
  switch (reason) {
    case VoFrameReason::kNone:
      return "none";
    case VoFrameReason::kReferenceFrame:
      return "new reference frame";
    case VoFrameReason::kInsufficientMotion:
      return "insufficient motion since the reference frame";
    case VoFrameReason::kLowParallax:
      return "low parallax";
    case VoFrameReason::kEssentialFailed:
      return "no essential matrix";
    case VoFrameReason::kTooFewFeatures:
      return "too few features";
    case VoFrameReason::kTooFewTracks:
      return "too few tracked map points";
    case VoFrameReason::kPnpFailed:
      return "PnP failed";
    case VoFrameReason::kTooFewInliers:
      return "too few PnP inliers";
    case VoFrameReason::kEmptyFrame:
      return "empty frame";
    case VoFrameReason::kWrongSize:
      return "frame size differs from the camera model";
    case VoFrameReason::kWrongType:
      return "frame is not 8-bit single channel";
    case VoFrameReason::kConstantFrame:
      return "constant frame";
    case VoFrameReason::kNonMonotonicTime:
      return "stamp not after the previous frame";
  }
  return "unknown";
}

}  // namespace radcal::vo
