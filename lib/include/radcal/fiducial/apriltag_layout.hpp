// AprilTagLayout: where the tags of a target are, which defines the world of their poses.
//
// A target is one tag or several (a grid on a board, tags on the walls of a room); each tag has an
// id, a size and a pose T_layout_tag in the layout frame, which is the world w of the camera poses.
// The tag frame has its origin at the tag's centre, x along the tag's columns (to the right of the
// printed tag), y along its rows (down) and z into the tag, like the chessboard's frame. The four
// detected corners of a tag of size s are therefore
//   (-s/2, +s/2, 0), (+s/2, +s/2, 0), (+s/2, -s/2, 0), (-s/2, -s/2, 0)
// in libapriltag's order (bottom-left, bottom-right, top-right, top-left of the printed tag), and
// the layout needs nothing else: every correspondence comes with its 3-D point.
//
// Grid() lays out columns x rows equal tags with a gap between their detected squares, ids growing
// along the rows (x) first; its origin is the top-left corner of the first tag's detected square,
// x along the columns, y along the rows, z into the board.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "radcal/geometry/se3.hpp"

namespace radcal::fiducial {

struct AprilTagLayout {
  struct Tag {
    int id = 0;
    /// Edge of the detected square [m] (see apriltag_family.hpp).
    double size_m = 0.0;
    geometry::SE3<double> T_layout_tag;

    /// The detected corners in the layout frame, in libapriltag's order.
    std::array<Eigen::Vector3d, 4> CornersInLayout() const;
  };
  std::vector<Tag> tags;

  /// One tag at the origin: the world is the tag frame.
  static AprilTagLayout SingleTag(int id, double size_m);
  /// columns x rows tags of size_m, spacing_m apart, ids first_id, first_id + 1, ...
  static AprilTagLayout Grid(int columns, int rows, double size_m, double spacing_m,
                             int first_id = 0);

  /// The tag with `id`, or null.
  const Tag* Find(int id) const;

  /// At least one tag, ids non-negative and unique, sizes finite and positive, rotations
  /// orthonormal (to 1e-9).
  bool IsValid(std::string* error) const;
};

}  // namespace radcal::fiducial
