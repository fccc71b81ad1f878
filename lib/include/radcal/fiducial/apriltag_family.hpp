// AprilTagFamily: one family of AprilTag codes (libapriltag), owned, and the images of its tags.
//
// A family fixes the bit layout of its tags: tag36h11 has 587 codes of 6 x 6 data bits inside a
// black border, a white border around that, 10 x 10 cells in all (total_width), and the corners
// that the detector reports are those of the square width_at_border = 8 cells wide, the black
// border's outer edge. A tag's printed size in radcal is the edge of that square, as in
// libapriltag's pose code and Kalibr. "Reversed border" families (tagStandard41h12, tagCircle*)
// put the detected square inside the data bits; the same rule (width_at_border cells) applies.
//
// The families are created by name so that a configuration file or the CLI can choose one, and
// destroyed with their own destructor; an object is movable, not copyable.
#pragma once

#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "radcal/core/result.hpp"

struct apriltag_family;  // libapriltag

namespace radcal::fiducial {

class AprilTagFamily {
 public:
  /// tag36h11, tag36h10, tag25h9, tag16h5, tagCircle21h7, tagCircle49h12, tagCustom48h12,
  /// tagStandard41h12, tagStandard52h13. kInvalidArgument for any other name.
  static Result<AprilTagFamily> Create(std::string_view name);
  static const std::vector<std::string>& KnownNames();

  const std::string& name() const { return name_; }
  /// Number of distinct tags (ids 0 .. code_count() - 1).
  int code_count() const;
  /// Cells across the whole tag image and across the detected square.
  int total_width_cells() const;
  int border_width_cells() const;

  /// Image of tag `id`, one pixel per cell, total_width_cells() square, CV_8UC1 with 0 for black
  /// and 255 for white, row 0 at the top of the printed tag. kOutOfRange for an unknown id.
  Result<cv::Mat> Image(int id) const;

  /// The libapriltag family, for the detector.
  apriltag_family* raw() const { return family_.get(); }

 private:
  using Destroy = void (*)(apriltag_family*);
  AprilTagFamily(std::string name, apriltag_family* family, Destroy destroy);

  std::string name_;
  std::unique_ptr<apriltag_family, Destroy> family_;
};

}  // namespace radcal::fiducial
