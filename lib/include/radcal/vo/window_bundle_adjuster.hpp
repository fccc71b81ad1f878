// Windowed bundle adjustment over the last keyframes of the map (Ceres).
//
// Each observation of a map point in a window keyframe contributes the reprojection residual
// focal * (pi(R_cw p_w + t_cw) - x), in pixels, under a Huber loss so that a track that slid along
// an edge pulls with a bounded force. Keyframe poses are (quaternion, translation) blocks on
// Ceres' EigenQuaternionManifold; points observed by fewer than two window keyframes are left out
// (one ray does not fix a depth).
//
// Gauge: a monocular problem is invariant to a similarity (7 dof), so some of it must be held.
// With three or more keyframes the two oldest are held constant: they carry the world frame and the
// scale that earlier windows settled, so the scale is passed on from window to window instead of
// floating. With exactly two keyframes (the initialisation) the first is held and the second's
// translation is kept on the unit sphere (ceres::SphereManifold), which fixes the scale as the
// initialisation defined it; this case requires the first keyframe at the world origin.
//
// After the solve, observations whose error exceeds the outlier threshold are removed, and points
// left with fewer than two observations or behind a camera are erased.
#pragma once

#include <cstddef>
#include <optional>

#include "radcal/vo/vo_map.hpp"

namespace radcal::vo {

struct WindowBundleAdjustmentOptions {
  double focal_px = 500.0;
  int max_iterations = 10;
  double huber_px = 1.0;
  double outlier_px = 3.0;
  /// Oldest keyframes held constant when the window has more than two.
  int fixed_keyframes = 2;
};

struct WindowBundleAdjustmentSummary {
  std::size_t observations = 0;
  std::size_t removed_observations = 0;
  std::size_t erased_points = 0;
  /// Reprojection RMS of the kept observations after the solve [px].
  double rms_px = 0.0;
};

/// Adjusts every keyframe and point of `map` in place. std::nullopt if the problem has nothing to
/// adjust, a held keyframe shares no point with the window (the gauge would not be fixed), or Ceres
/// reports an unusable solution; the map is then unchanged.
std::optional<WindowBundleAdjustmentSummary> AdjustWindow(
    const WindowBundleAdjustmentOptions& options, VoMap* map);

}  // namespace radcal::vo
