#include "radcal/fiducial/apriltag_layout.hpp"

#include <Eigen/LU>
#include <cmath>
#include <set>

#include "radcal/core/result.hpp"
#include "radcal/geometry/rotation_matrix_check.hpp"

namespace radcal::fiducial {

std::array<Eigen::Vector3d, 4> AprilTagLayout::Tag::CornersInLayout() const {
  const double h = 0.5 * size_m;
  return {T_layout_tag * Eigen::Vector3d(-h, h, 0.0), T_layout_tag * Eigen::Vector3d(h, h, 0.0),
          T_layout_tag * Eigen::Vector3d(h, -h, 0.0), T_layout_tag * Eigen::Vector3d(-h, -h, 0.0)};
}

AprilTagLayout AprilTagLayout::SingleTag(int id, double size_m) {
  AprilTagLayout layout;
  layout.tags.push_back(Tag{id, size_m, geometry::SE3<double>::Identity()});
  return layout;
}

AprilTagLayout AprilTagLayout::Grid(int columns, int rows, double size_m, double spacing_m,
                                    int first_id) {
  AprilTagLayout layout;
  const double pitch_m = size_m + spacing_m;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < columns; ++c) {
      Tag tag{first_id + r * columns + c, size_m, geometry::SE3<double>::Identity()};
      tag.T_layout_tag.t =
          Eigen::Vector3d(c * pitch_m + 0.5 * size_m, r * pitch_m + 0.5 * size_m, 0.0);
      layout.tags.push_back(tag);
    }
  }
  return layout;
}

const AprilTagLayout::Tag* AprilTagLayout::Find(int id) const {
  for (const Tag& tag : tags) {
    if (tag.id == id) return &tag;
  }
  return nullptr;
}

bool AprilTagLayout::IsValid(std::string* error) const {
  if (tags.empty()) return Fail(error, "AprilTag layout has no tags");
  std::set<int> ids;
  for (const Tag& tag : tags) {
    const std::string which = "AprilTag layout tag " + std::to_string(tag.id);
    if (tag.id < 0) return Fail(error, which + ": id must be >= 0");
    if (!ids.insert(tag.id).second) return Fail(error, which + ": id appears twice");
    if (!(tag.size_m > 0.0) || !std::isfinite(tag.size_m)) {
      return Fail(error, which + ": size_m must be finite and > 0");
    }
    const Eigen::Matrix3d& R = tag.T_layout_tag.R;
    if (!geometry::IsRotationMatrix(R) || !tag.T_layout_tag.t.allFinite()) {
      return Fail(error, which + ": T_layout_tag must be a finite rigid transform");
    }
  }
  return true;
}

}  // namespace radcal::fiducial
