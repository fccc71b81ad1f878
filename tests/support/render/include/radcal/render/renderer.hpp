// Renderer: ray casting of textured planes through a distorted camera, for synthetic image tests.
//
// Every image sample casts the ray of its sub-pixel position (CameraModel::Bearing, so lens
// distortion is exact rather than a remap of an undistorted image), finds the nearest plane it
// hits inside its rectangle, and reads the texture bilinearly at the pyramid level that matches
// the sample's footprint. Each pixel averages supersampling x supersampling samples on a regular
// grid (a box filter: edges land at sub-pixel accurate positions, as a real sensor integrates light
// over its pixel), optionally blurred by a Gaussian point-spread function, then Gaussian intensity
// noise is added and the value rounded to 8 bits.
//
// Speed. Undistorting every sample's pixel is an iterative inverse per ray, so the bearings are
// computed once per camera and kept, grouped in 8 x 8 pixel tiles. Each tile also keeps a bounding
// cone of its rays; per frame, a plane is tested only in the tiles whose cone meets the cone of
// rays through the plane's rectangle, so a room of six planes costs about one ray-plane test per
// ray. Construct a Renderer once per camera and reuse it for a sequence; RenderImage does that for
// the caller by keeping the renderer of the last camera it saw (per thread). A 640 x 480 frame
// of the textured room costs about 16 ms of CPU at supersampling 2 on the build machine (measured
// while it was shared, bench/render_bench.cpp); the per-camera precomputation is a one-off.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "radcal/camera/camera_model.hpp"
#include "radcal/geometry/se3.hpp"
#include "radcal/render/render_scene.hpp"

namespace radcal::render {

struct RenderOptions {
  /// Samples per pixel along each axis, box filtered: sub-pixel-accurate edges.
  int supersampling = 3;
  /// Standard deviation of a Gaussian point-spread function applied after the box filter [px];
  /// 0 renders the ideal pixel-integrated image. Real optics blur by about half a pixel or more,
  /// and sub-pixel corner detectors are biased towards pixel centres on images sharper than that.
  double blur_sigma_px = 0.0;
  /// Standard deviation of the additive Gaussian intensity noise [gray levels].
  double noise_sigma_gray = 0.0;
  /// Seed of the noise; the same seed gives the same noise image.
  std::uint64_t noise_seed = 1;
};

class Renderer {
 public:
  /// Precomputes the bearings of camera's samples; asserts camera.IsValid and supersampling >= 1.
  Renderer(const camera::CameraModel& camera, int supersampling);

  const camera::CameraModel& camera() const { return camera_; }
  int supersampling() const { return supersampling_; }

  /// CV_8UC1 image of camera.width_px x camera.height_px seen from T_wc (p_w = R_wc p_c + t_wc).
  /// Asserts options.supersampling == supersampling().
  cv::Mat Render(const RenderScene& scene, const geometry::SE3<double>& T_wc,
                 const RenderOptions& options) const;

 private:
  struct Tile {
    int x0_px = 0, y0_px = 0, width_px = 0, height_px = 0;
    std::size_t first_ray = 0;
    Eigen::Vector3f axis = Eigen::Vector3f::UnitZ();  // unit mean direction of the tile's rays
    float chord = 0.0f;                               // max |bearing - axis| over the tile
    float sample_angle_rad = 0.0f;                    // angular size of one sample at the axis
  };

  camera::CameraModel camera_;
  int supersampling_ = 1;
  std::vector<Tile> tiles_;
  // Unit bearings of the samples, tile by tile, in each tile pixel by pixel (row-major) and in each
  // pixel sample by sample (row-major); a sample whose pixel cannot be undistorted is (0, 0, 0)
  // and sees the background.
  std::vector<float> ray_x_, ray_y_, ray_z_;
};

/// Renders with a Renderer for (camera, options.supersampling), reused while the camera and the
/// supersampling stay the same from call to call on this thread.
cv::Mat RenderImage(const RenderScene& scene, const camera::CameraModel& camera,
                    const geometry::SE3<double>& T_wc, const RenderOptions& options);

/// Distance [m] along the unit camera-frame ray bearing_c from the camera at T_wc to the nearest
/// plane it hits, or std::nullopt if it hits none: the exact depth behind a rendered pixel, for
/// tests that compare tracked features with the geometry.
std::optional<double> RayDistance(const RenderScene& scene, const geometry::SE3<double>& T_wc,
                                  const Eigen::Vector3d& bearing_c);

}  // namespace radcal::render
