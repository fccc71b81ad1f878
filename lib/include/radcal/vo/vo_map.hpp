// VoMap: the keyframes of the bundle-adjustment window and the map points they observe.
//
// Every feature track has a never-reused id, and a map point is keyed by the id of the track that
// produced it: a track is one physical point followed through the images, so it needs no separate
// data association. A keyframe stores its pose and the normalised coordinates of every track alive
// at that frame, whether or not the track has a point yet; a later keyframe can then triangulate
// the track from the oldest keyframe that saw it (the longest baseline). Only the last few
// keyframes are kept: a point that none of them observes is no longer tracked either and is dropped
// with them.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <deque>
#include <unordered_map>

#include "radcal/core/time.hpp"
#include "radcal/geometry/se3.hpp"

namespace radcal::vo {

using TrackId = std::uint64_t;

struct MapPoint {
  Eigen::Vector3d p_w = Eigen::Vector3d::Zero();
};

struct Keyframe {
  Timestamp stamp;
  /// World -> camera.
  geometry::SE3<double> T_cw;
  /// Undistorted normalised coordinates of each track alive at this frame.
  std::unordered_map<TrackId, Eigen::Vector2d> observations;
};

struct VoMap {
  /// Oldest first.
  std::deque<Keyframe> keyframes;
  std::unordered_map<TrackId, MapPoint> points;

  void Clear() {
    keyframes.clear();
    points.clear();
  }
  /// Drops the oldest keyframe and every point that no remaining keyframe observes.
  void PopOldestKeyframe();
};

}  // namespace radcal::vo
