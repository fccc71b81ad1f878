// CameraSegment: one stretch of camera poses that shares a world frame and a scale.
//
// Monocular visual odometry loses tracking now and then and re-initialises with a new world frame
// and a new, unrelated scale; it tags every pose with the segment it belongs to
// (StampedPose::segment). The calibration fits one trajectory and one scale per segment and
// shares T_cr and tau between them, so it first splits the pose stream into its segments. The
// rules that make the split well defined:
//   - every segment is one contiguous run of the input (a segment id that comes back after another
//     one is an error: a tracker never resumes an old segment);
//   - stamps increase strictly within a segment;
//   - segments do not overlap in time (sorted by their first stamp, each ends before the next
//     begins): two trajectories of the same camera at the same instant contradict each other.
// A source with one consistent frame (fiducials, SLAM with loop closure, GNSS/INS) puts every pose
// in segment 0, and the split is the whole input.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "radcal/core/result.hpp"
#include "radcal/core/stamped_pose.hpp"

namespace radcal::calib {

/// The poses [begin, end) of the input that carry StampedPose::segment == id.
struct CameraSegment {
  std::uint32_t id = 0;
  std::size_t begin = 0;
  std::size_t end = 0;

  std::size_t size() const { return end - begin; }
  /// A copy of the segment's poses.
  std::vector<StampedPose> Poses(const std::vector<StampedPose>& all) const;
};

/// The segments sorted by time, or an InvalidArgument error naming the pose or the segments at
/// fault: a non-finite pose, stamps that do not increase within a segment, a segment split into
/// several runs, two segments that overlap in time. Empty input gives no segments.
Result<std::vector<CameraSegment>> SplitCameraSegments(const std::vector<StampedPose>& poses);

}  // namespace radcal::calib
