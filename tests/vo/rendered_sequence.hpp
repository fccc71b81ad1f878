// Rendered test sequences: the simulator's handheld camera trajectory inside a textured room.
#pragma once

#include <cstdint>
#include <vector>

#include "radcal/camera/camera_model.hpp"
#include "radcal/render/render_scene.hpp"
#include "radcal/render/renderer.hpp"
#include "radcal/sim/scenario.hpp"

namespace radcal::vo::testing {

/// A 640 x 480 camera with 500 px focal length (65 deg horizontal field of view) and mild barrel
/// distortion, so that the odometry's undistortion of the tracked points is exercised.
inline camera::CameraModel TestCamera() {
  camera::CameraModel camera;
  camera.width_px = 640;
  camera.height_px = 480;
  camera.fx_px = 500.0;
  camera.fy_px = 500.0;
  camera.cx_px = 319.5;
  camera.cy_px = 239.5;
  camera.distortion = camera::DistortionModel::kRadialTangential;
  camera.distortion_coefficients = {-0.08, 0.01, 0.0005, -0.0003};
  return camera;
}

/// The handheld scenario of `seed` at 30 Hz, its room, and the true camera pose at each instant.
struct RenderedSequence {
  sim::Scenario scenario;
  render::RenderScene room;
  camera::CameraModel camera = TestCamera();
  render::RenderOptions render_options;

  RenderedSequence(std::uint64_t seed, double duration_s)
      : scenario(sim::GenerateScenario([&] {
          sim::ScenarioOptions options =
              sim::ScenarioOptions::ForProfile(sim::TrajectoryProfile::kHandheld, seed);
          options.duration_s = duration_s;
          return options;
        }())),
        room(render::TexturedRoomScene(scenario.scene.bounds_s, seed)),
        renderer_(camera, kSupersampling) {
    render_options.supersampling = kSupersampling;
    render_options.noise_sigma_gray = 2.0;
  }

  std::size_t size() const { return scenario.camera_poses.size(); }
  Timestamp stamp(std::size_t i) const { return scenario.camera_poses[i].stamp; }
  /// True camera pose in the scene frame, T_sc.
  geometry::SE3<double> T_sc(std::size_t i) const {
    return scenario.rig.CameraState(stamp(i)).T_sx;
  }
  /// Frame i with its own noise.
  cv::Mat Render(std::size_t i) {
    render_options.noise_seed = i + 1;
    return renderer_.Render(room, T_sc(i), render_options);
  }

 private:
  // 2 x 2 samples per pixel: edges within a few hundredths of a pixel, and 640 x 480 frames at
  // ~10 ms each, so a 30 s sequence renders in about ten seconds.
  static constexpr int kSupersampling = 2;
  render::Renderer renderer_;
};

}  // namespace radcal::vo::testing
