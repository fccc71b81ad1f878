#include "radcal/calib/camera_segment.hpp"

#include <algorithm>
#include <cstdio>
#include <string>

namespace radcal::calib {
namespace {

Error Invalid(std::string message) {
  return Error{ErrorCode::kInvalidArgument, std::move(message)};
}

// "1.2500 s to 3.0000 s" after the first pose of the input, for messages.
std::string Span(const std::vector<StampedPose>& poses, const CameraSegment& segment) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.4f s to %.4f s",
                ToSeconds(poses[segment.begin].stamp - poses.front().stamp),
                ToSeconds(poses[segment.end - 1].stamp - poses.front().stamp));
  return buffer;
}

}  // namespace

std::vector<StampedPose> CameraSegment::Poses(const std::vector<StampedPose>& all) const {
  return std::vector<StampedPose>(all.begin() + static_cast<std::ptrdiff_t>(begin),
                                  all.begin() + static_cast<std::ptrdiff_t>(end));
}

Result<std::vector<CameraSegment>> SplitCameraSegments(const std::vector<StampedPose>& poses) {
  std::vector<CameraSegment> segments;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const StampedPose& p = poses[i];
    if (!p.p_world_body.allFinite() || !p.q_world_body.coeffs().allFinite() ||
        p.q_world_body.norm() < 1e-6) {
      return Invalid("camera pose " + std::to_string(i) +
                     ": non-finite position or zero quaternion");
    }
    if (i > 0 && poses[i - 1].segment == p.segment) {
      if (!(poses[i - 1].stamp < p.stamp)) {
        return Invalid("camera pose " + std::to_string(i) + ": stamps must increase strictly");
      }
      continue;
    }
    for (const CameraSegment& segment : segments) {
      if (segment.id == p.segment) {
        return Invalid("camera pose " + std::to_string(i) + ": segment " +
                       std::to_string(p.segment) + " resumes after segment " +
                       std::to_string(poses[i - 1].segment) +
                       "; each segment must be one contiguous run of poses");
      }
    }
    if (!segments.empty()) segments.back().end = i;
    segments.push_back({p.segment, i, poses.size()});
  }
  std::sort(segments.begin(), segments.end(),
            [&poses](const CameraSegment& a, const CameraSegment& b) {
              return poses[a.begin].stamp < poses[b.begin].stamp;
            });
  for (std::size_t k = 1; k < segments.size(); ++k) {
    const CameraSegment& a = segments[k - 1];
    const CameraSegment& b = segments[k];
    if (!(poses[a.end - 1].stamp < poses[b.begin].stamp)) {
      return Invalid("camera segments " + std::to_string(a.id) + " (" + Span(poses, a) + ") and " +
                     std::to_string(b.id) + " (" + Span(poses, b) +
                     ") overlap in time; segments must not share any stretch of time");
    }
  }
  return segments;
}

}  // namespace radcal::calib
