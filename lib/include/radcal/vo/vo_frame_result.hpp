// VoFrameResult: what the visual odometry says about one frame, with or without a pose.
//
// A monocular odometry knows the camera's motion only up to one global scale, and that scale is
// chosen afresh every time it (re)initialises: the first two keyframes of a segment are one camera
// unit apart. The calibration therefore fits one scale per segment, and every pose carries the id
// of the segment it belongs to. Ids start at 0 and increase by one at every initialisation, so two
// segments never share an id even if the second starts from the same place as the first.
//
// A frame without a pose says why (still initialising, tracking lost, frame rejected), never with a
// guessed pose: the calibration would take a guess for a measurement. T_wc maps camera points into
// the segment's world frame, which is the camera frame of the segment's first keyframe.
#pragma once

#include <cstddef>
#include <optional>

#include "radcal/core/time.hpp"
#include "radcal/geometry/se3.hpp"

namespace radcal::vo {

enum class VoFrameStatus {
  kTracking,      // a pose in the current segment
  kInitialising,  // no segment yet (or after a loss): waiting for enough parallax
  kLost,          // tracking was lost at this frame; the next frames re-initialise
  kRejected,      // the frame itself is unusable and was skipped; the odometry state is unchanged
};

/// Why a frame has no pose (kNone when it has one).
enum class VoFrameReason {
  kNone,
  // kInitialising
  kReferenceFrame,      // this frame became the reference of a new initialisation
  kInsufficientMotion,  // tracks have not moved far enough from the reference yet
  kLowParallax,         // an essential matrix was found but its points lack parallax (rotation)
  kEssentialFailed,     // no essential matrix with enough inliers
  kTooFewFeatures,      // the reference frame or its tracks have too few corners
  // kLost
  kTooFewTracks,   // fewer tracked map points than VoOptions::min_tracked_points
  kPnpFailed,      // PnP RANSAC found no pose
  kTooFewInliers,  // a PnP pose with fewer inliers than VoOptions::min_pnp_inliers
  // kRejected
  kEmptyFrame,        // no pixels
  kWrongSize,         // not the camera model's resolution
  kWrongType,         // not CV_8UC1
  kConstantFrame,     // every pixel the same value (an all-black or all-white buffer)
  kNonMonotonicTime,  // stamp not after the previous accepted frame's
};

const char* ToString(VoFrameStatus status);
const char* ToString(VoFrameReason reason);

struct VoQuality {
  /// Feature tracks alive after this frame, and how many of them have a map point.
  std::size_t tracked_features = 0;
  std::size_t tracked_map_points = 0;
  /// PnP (or, at a keyframe, bundle-adjustment) inliers and their reprojection RMS [px].
  std::size_t inliers = 0;
  double reprojection_rms_px = 0.0;
};

struct VoFrameResult {
  Timestamp stamp;
  VoFrameStatus status = VoFrameStatus::kInitialising;
  VoFrameReason reason = VoFrameReason::kNone;
  /// Set exactly when status == kTracking; in the segment's world frame and scale.
  std::optional<geometry::SE3<double>> T_wc;
  /// The segment of the pose; -1 without a pose.
  int segment_id = -1;
  /// This frame was made a keyframe (its pose comes from the windowed bundle adjustment).
  bool keyframe = false;
  VoQuality quality;

  bool HasPose() const { return T_wc.has_value(); }
};

}  // namespace radcal::vo
