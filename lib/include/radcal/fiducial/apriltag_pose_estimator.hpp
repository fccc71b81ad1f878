// AprilTagPoseEstimator: metric camera egomotion from AprilTags of a known layout.
//
// libapriltag (Olson 2011, Wang and Olson 2016) finds quads, decodes their bits and refines their
// edges; each decoded tag of the layout contributes its four corners, whose order the code fixes
// (no rotation ambiguity, unlike a plain chessboard). Tags that are not in the layout, tags decoded
// with more bit errors than allowed or with a weak decision margin, and ids seen twice in one frame
// (a reflection, a duplicate print) are ignored. The corners of all remaining tags go to one
// PnpSolver problem, so a layout seen partly still gives one pose in the layout frame.
//
// libapriltag reports pixel coordinates whose pixel centres sit at +0.5 (a pixel covers [i, i+1));
// they are shifted by -0.5 into the OpenCV convention that CameraModel uses.
//
// The detector keeps scratch state, so Estimate is not const and an estimator must not be shared
// between threads.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "radcal/camera/camera_model.hpp"
#include "radcal/core/result.hpp"
#include "radcal/fiducial/apriltag_family.hpp"
#include "radcal/fiducial/apriltag_layout.hpp"
#include "radcal/fiducial/fiducial_pose.hpp"
#include "radcal/fiducial/pnp_solver.hpp"

struct apriltag_detector;  // libapriltag

namespace radcal::fiducial {

struct AprilTagOptions {
  std::string family = "tag36h11";
  AprilTagLayout layout = AprilTagLayout::SingleTag(0, 0.16);
  /// Quad detection on an image decimated by this factor: 2 is about 3x faster, the corners are
  /// still refined on the full image (refine_edges) but small tags are lost.
  float quad_decimate = 1.0f;
  /// Gaussian blur before quad detection [px]; 0 for none. Helps with very noisy images.
  float quad_sigma = 0.0f;
  /// Refine the quad's edges on the full-resolution image (needed for sub-pixel corners).
  bool refine_edges = true;
  /// Bit errors that the decoder corrects; more finds worn tags but accepts more false tags.
  int max_hamming = 1;
  /// Detections whose decision margin is below this are discarded (libapriltag's confidence).
  double min_decision_margin = 30.0;
  /// Detector threads.
  int threads = 1;
  PnpOptions pnp;

  bool IsValid(std::string* error) const;
};

class AprilTagPoseEstimator {
 public:
  /// kInvalidArgument if the options are not valid (the message says which) or the family is
  /// unknown, kOutOfRange if a layout id is beyond the family's codes.
  static Result<AprilTagPoseEstimator> Create(const camera::CameraModel& camera,
                                              const AprilTagOptions& options);

  AprilTagPoseEstimator(AprilTagPoseEstimator&&) noexcept;
  AprilTagPoseEstimator& operator=(AprilTagPoseEstimator&&) noexcept;
  ~AprilTagPoseEstimator();

  const AprilTagOptions& options() const { return options_; }
  const AprilTagFamily& family() const { return family_; }

  /// The corners of the layout's tags in view: points_w[i] (layout frame, metres) is seen at
  /// pixels_px[i], four per tag in libapriltag's order, tags by ascending id. Returns kOk,
  /// kInvalidImage or kNotFound; on failure *message says why and both vectors are empty.
  FiducialStatus DetectCorners(const cv::Mat& image, std::vector<Eigen::Vector3d>* points_w,
                               std::vector<Eigen::Vector2d>* pixels_px, std::string* message);

  /// The pose of the camera in the layout frame. `image` is 8-bit gray, BGR or BGRA of the camera
  /// model's size; anything else is invalid_image, never a crash.
  FiducialPose Estimate(const cv::Mat& image);

 private:
  struct DetectorDeleter {
    void operator()(apriltag_detector* detector) const;
  };
  AprilTagPoseEstimator(const camera::CameraModel& camera, const AprilTagOptions& options,
                        AprilTagFamily family);

  AprilTagOptions options_;
  PnpSolver solver_;
  AprilTagFamily family_;
  std::unique_ptr<apriltag_detector, DetectorDeleter> detector_;
};

}  // namespace radcal::fiducial
