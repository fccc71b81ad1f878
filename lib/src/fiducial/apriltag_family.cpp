#include "radcal/fiducial/apriltag_family.hpp"

#include <apriltag/apriltag.h>
#include <apriltag/tag16h5.h>
#include <apriltag/tag25h9.h>
#include <apriltag/tag36h10.h>
#include <apriltag/tag36h11.h>
#include <apriltag/tagCircle21h7.h>
#include <apriltag/tagCircle49h12.h>
#include <apriltag/tagCustom48h12.h>
#include <apriltag/tagStandard41h12.h>
#include <apriltag/tagStandard52h13.h>

#include <array>
#include <utility>

namespace radcal::fiducial {
namespace {

struct FamilyEntry {
  const char* name;
  apriltag_family_t* (*create)();
  void (*destroy)(apriltag_family_t*);
};

constexpr std::array<FamilyEntry, 9> kFamilies = {{
    {"tag36h11", tag36h11_create, tag36h11_destroy},
    {"tag36h10", tag36h10_create, tag36h10_destroy},
    {"tag25h9", tag25h9_create, tag25h9_destroy},
    {"tag16h5", tag16h5_create, tag16h5_destroy},
    {"tagCircle21h7", tagCircle21h7_create, tagCircle21h7_destroy},
    {"tagCircle49h12", tagCircle49h12_create, tagCircle49h12_destroy},
    {"tagCustom48h12", tagCustom48h12_create, tagCustom48h12_destroy},
    {"tagStandard41h12", tagStandard41h12_create, tagStandard41h12_destroy},
    {"tagStandard52h13", tagStandard52h13_create, tagStandard52h13_destroy},
}};

}  // namespace

Result<AprilTagFamily> AprilTagFamily::Create(std::string_view name) {
  for (const FamilyEntry& entry : kFamilies) {
    if (name == entry.name) return AprilTagFamily(entry.name, entry.create(), entry.destroy);
  }
  std::string known;
  for (const std::string& n : KnownNames()) known += (known.empty() ? "" : ", ") + n;
  return Error{ErrorCode::kInvalidArgument,
               "unknown AprilTag family '" + std::string(name) + "' (known: " + known + ")"};
}

const std::vector<std::string>& AprilTagFamily::KnownNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (const FamilyEntry& entry : kFamilies) out.emplace_back(entry.name);
    return out;
  }();
  return names;
}

AprilTagFamily::AprilTagFamily(std::string name, apriltag_family* family, Destroy destroy)
    : name_(std::move(name)), family_(family, destroy) {}

int AprilTagFamily::code_count() const {
  return static_cast<int>(family_->ncodes);
}

int AprilTagFamily::total_width_cells() const {
  return family_->total_width;
}

int AprilTagFamily::border_width_cells() const {
  return family_->width_at_border;
}

Result<cv::Mat> AprilTagFamily::Image(int id) const {
  if (id < 0 || id >= code_count()) {
    return Error{ErrorCode::kOutOfRange, "AprilTag id " + std::to_string(id) + " is not in " +
                                             name_ + " (ids 0.." +
                                             std::to_string(code_count() - 1) + ")"};
  }
  image_u8_t* image = apriltag_to_image(family_.get(), id);
  // apriltag_to_image writes 0 and 255; clone so that the libapriltag buffer can be freed.
  const cv::Mat tag = cv::Mat(image->height, image->width, CV_8UC1, image->buf,
                              static_cast<std::size_t>(image->stride))
                          .clone();
  image_u8_destroy(image);
  return tag;
}

}  // namespace radcal::fiducial
