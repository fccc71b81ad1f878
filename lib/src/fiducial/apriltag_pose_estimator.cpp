#include "radcal/fiducial/apriltag_pose_estimator.hpp"

#include <apriltag/apriltag.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <map>
#include <utility>

#include "gray_image.hpp"
#include "radcal/core/result.hpp"

namespace radcal::fiducial {
namespace {

// libapriltag puts pixel centres at +0.5, OpenCV and CameraModel at integers.
constexpr double kAprilTagPixelOffset = 0.5;

}  // namespace

bool AprilTagOptions::IsValid(std::string* error) const {
  if (family.empty()) return Fail(error, "apriltag.family must not be empty");
  if (!layout.IsValid(error)) return false;
  if (!(quad_decimate >= 1.0f && quad_decimate <= 8.0f)) {
    return Fail(error, "apriltag.quad_decimate must be in [1, 8]");
  }
  if (!(quad_sigma >= 0.0f && quad_sigma <= 10.0f)) {
    return Fail(error, "apriltag.quad_sigma must be in [0, 10]");
  }
  if (max_hamming < 0 || max_hamming > 3) return Fail(error, "apriltag.max_hamming must be 0..3");
  if (!(min_decision_margin >= 0.0) || !std::isfinite(min_decision_margin)) {
    return Fail(error, "apriltag.min_decision_margin must be finite and >= 0");
  }
  if (threads < 1 || threads > 64) return Fail(error, "apriltag.threads must be 1..64");
  return pnp.IsValid(error);
}

void AprilTagPoseEstimator::DetectorDeleter::operator()(apriltag_detector* detector) const {
  apriltag_detector_destroy(detector);
}

Result<AprilTagPoseEstimator> AprilTagPoseEstimator::Create(const camera::CameraModel& camera,
                                                            const AprilTagOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) return Error{ErrorCode::kInvalidArgument, error};
  if (!camera.IsValid(&error)) return Error{ErrorCode::kInvalidArgument, error};
  Result<AprilTagFamily> family = AprilTagFamily::Create(options.family);
  if (!family) return family.error();
  for (const AprilTagLayout::Tag& tag : options.layout.tags) {
    if (tag.id >= family->code_count()) {
      return Error{ErrorCode::kOutOfRange, "AprilTag layout tag " + std::to_string(tag.id) +
                                               " is not in " + options.family + " (ids 0.." +
                                               std::to_string(family->code_count() - 1) + ")"};
    }
  }
  return AprilTagPoseEstimator(camera, options, std::move(family).value());
}

AprilTagPoseEstimator::AprilTagPoseEstimator(const camera::CameraModel& camera,
                                             const AprilTagOptions& options, AprilTagFamily family)
    : options_(options),
      solver_(camera, options.pnp),
      family_(std::move(family)),
      detector_(apriltag_detector_create()) {
  apriltag_detector_add_family_bits(detector_.get(), family_.raw(), options_.max_hamming);
  detector_->quad_decimate = options_.quad_decimate;
  detector_->quad_sigma = options_.quad_sigma;
  detector_->refine_edges = options_.refine_edges;
  detector_->nthreads = options_.threads;
}

AprilTagPoseEstimator::AprilTagPoseEstimator(AprilTagPoseEstimator&&) noexcept = default;
AprilTagPoseEstimator& AprilTagPoseEstimator::operator=(AprilTagPoseEstimator&&) noexcept = default;
AprilTagPoseEstimator::~AprilTagPoseEstimator() = default;

FiducialStatus AprilTagPoseEstimator::DetectCorners(const cv::Mat& image,
                                                    std::vector<Eigen::Vector3d>* points_w,
                                                    std::vector<Eigen::Vector2d>* pixels_px,
                                                    std::string* message) {
  points_w->clear();
  pixels_px->clear();
  cv::Mat gray;
  if (!detail::ToGrayImage(image, solver_.camera(), &gray, message)) {
    return FiducialStatus::kInvalidImage;
  }
  if (!gray.isContinuous()) gray = gray.clone();
  image_u8_t frame{gray.cols, gray.rows, gray.cols, gray.data};
  zarray_t* detections = apriltag_detector_detect(detector_.get(), &frame);

  // id -> corners [px]; an id seen twice is ambiguous and dropped (nullopt).
  std::map<int, std::optional<std::array<Eigen::Vector2d, 4>>> seen;
  int decoded = 0;
  for (int k = 0; k < zarray_size(detections); ++k) {
    apriltag_detection_t* detection = nullptr;
    zarray_get(detections, k, &detection);
    ++decoded;
    if (detection->hamming > options_.max_hamming ||
        static_cast<double>(detection->decision_margin) < options_.min_decision_margin ||
        options_.layout.Find(detection->id) == nullptr) {
      continue;
    }
    std::array<Eigen::Vector2d, 4> corners;
    for (int c = 0; c < 4; ++c) {
      corners[static_cast<std::size_t>(c)] = Eigen::Vector2d(
          detection->p[c][0] - kAprilTagPixelOffset, detection->p[c][1] - kAprilTagPixelOffset);
    }
    const auto [it, inserted] = seen.emplace(detection->id, corners);
    if (!inserted) it->second.reset();
  }
  apriltag_detections_destroy(detections);

  for (const auto& [id, corners] : seen) {
    if (!corners) continue;
    const std::array<Eigen::Vector3d, 4> corners_w = options_.layout.Find(id)->CornersInLayout();
    for (std::size_t c = 0; c < 4; ++c) {
      points_w->push_back(corners_w[c]);
      pixels_px->push_back((*corners)[c]);
    }
  }
  if (points_w->empty()) {
    *message = "no tag of the layout (" + options_.family + ", " +
               std::to_string(options_.layout.tags.size()) + " tags) decoded; " +
               std::to_string(decoded) + " detections in the frame";
    return FiducialStatus::kNotFound;
  }
  return FiducialStatus::kOk;
}

FiducialPose AprilTagPoseEstimator::Estimate(const cv::Mat& image) {
  std::vector<Eigen::Vector3d> points_w;
  std::vector<Eigen::Vector2d> pixels_px;
  FiducialPose pose;
  pose.status = DetectCorners(image, &points_w, &pixels_px, &pose.message);
  if (pose.status != FiducialStatus::kOk) return pose;
  return solver_.Solve(points_w, pixels_px);
}

}  // namespace radcal::fiducial
