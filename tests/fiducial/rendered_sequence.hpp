// Rendered camera sequences for the fiducial tests: the simulator's camera trajectory (a scenario
// whose world is the checkerboard frame that sim::GenerateScenario places ahead of the rig), the
// true pose at each camera instant, and the scenes the estimators look at.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "radcal/camera/camera_model.hpp"
#include "radcal/fiducial/apriltag_family.hpp"
#include "radcal/fiducial/apriltag_layout.hpp"
#include "radcal/fiducial/chessboard_pose_estimator.hpp"
#include "radcal/render/render_scene.hpp"
#include "radcal/render/textured_plane.hpp"
#include "radcal/sim/scenario.hpp"

namespace radcal::fiducial::test {

/// 12 x 9 squares of 6 cm (11 x 8 inner corners: one odd and one even count), 1.2 m ahead.
inline sim::CheckerboardOptions ChessboardTestBoard() {
  sim::CheckerboardOptions board;
  board.squares_x = 12;
  board.squares_y = 9;
  board.square_size_m = 0.06;
  board.distance_m = 1.2;
  return board;
}

/// The estimator options that match `board`.
inline ChessboardOptions ChessboardOptionsFor(const sim::CheckerboardOptions& board) {
  ChessboardOptions options;
  options.inner_corners_x = board.squares_x - 1;
  options.inner_corners_y = board.squares_y - 1;
  options.square_size_m = board.square_size_m;
  return options;
}

/// The agile profile (thesis Fig. 5.5b: small translation, fast rotation about three axes), so a
/// target 1.2 m ahead stays mostly in view; checkerboard source, so w is the board frame.
inline sim::Scenario AgileBoardScenario(const sim::CheckerboardOptions& board, double duration_s,
                                        std::uint64_t seed) {
  sim::ScenarioOptions options =
      sim::ScenarioOptions::ForProfile(sim::TrajectoryProfile::kAgile, seed);
  options.duration_s = duration_s;
  options.camera.rate_hz = 10.0;
  options.camera.source = sim::CameraPoseSource::kCheckerboardPnp;
  options.camera.board = board;
  return sim::GenerateScenario(options);
}

/// True T_wc (w = the scenario's board frame) at camera instants j / rate.
inline std::vector<geometry::SE3<double>> TruePoses(const sim::Scenario& scenario) {
  std::vector<geometry::SE3<double>> poses;
  const double period_s = 1.0 / scenario.options.camera.rate_hz;
  for (int j = 0; j * period_s < scenario.options.duration_s; ++j) {
    const Timestamp stamp = scenario.rig.start() + DurationFromSeconds(j * period_s);
    poses.push_back(scenario.truth.T_ws * scenario.rig.CameraState(stamp).T_sx);
  }
  return poses;
}

/// True if every point projects inside the image with `margin_px` to spare.
inline bool AllInView(const camera::CameraModel& camera, const geometry::SE3<double>& T_wc,
                      const std::vector<Eigen::Vector3d>& points_w, double margin_px) {
  const geometry::SE3<double> T_cw = T_wc.Inverse();
  for (const Eigen::Vector3d& p_w : points_w) {
    const std::optional<Eigen::Vector2d> uv = camera.Project(T_cw * p_w);
    if (!uv || uv->x() < margin_px || uv->y() < margin_px ||
        uv->x() > camera.width_px - 1 - margin_px || uv->y() > camera.height_px - 1 - margin_px) {
      return false;
    }
  }
  return true;
}

/// The chessboard's outline including its white border, which a detector needs to see.
inline std::vector<Eigen::Vector3d> BoardOutline(const sim::CheckerboardOptions& board) {
  const double s = board.square_size_m;
  const double x0 = -2.0 * s;
  const double y0 = -2.0 * s;
  const double x1 = board.squares_x * s;
  const double y1 = board.squares_y * s;
  return {{x0, y0, 0.0}, {x1, y0, 0.0}, {x1, y1, 0.0}, {x0, y1, 0.0}};
}

/// One textured plane per tag of the layout: the tag image (white border included) upsampled so
/// that the renderer's bilinear lookup blurs a cell edge over 1/16 of a cell only, in the gray
/// levels of the rendered chessboard (kept off 0 and 255 so that noise is not clipped).
inline render::RenderScene AprilTagScene(const AprilTagFamily& family,
                                         const AprilTagLayout& layout) {
  render::RenderScene scene;
  const int upsample = 16;
  for (const AprilTagLayout::Tag& tag : layout.tags) {
    const Result<cv::Mat> image = family.Image(tag.id);
    cv::Mat texture;
    cv::resize(image.value(), texture, cv::Size(), upsample, upsample, cv::INTER_NEAREST);
    texture.convertTo(texture, CV_8UC1,
                      (render::kCheckerboardLight - render::kCheckerboardDark) / 255.0,
                      render::kCheckerboardDark);
    render::TexturedPlane plane;
    const double width_m =
        tag.size_m * family.total_width_cells() / static_cast<double>(family.border_width_cells());
    geometry::SE3<double> T_tag_plane;
    T_tag_plane.t = Eigen::Vector3d(-0.5 * width_m, -0.5 * width_m, 0.0);
    plane.T_w_plane = tag.T_layout_tag * T_tag_plane;
    plane.width_m = width_m;
    plane.height_m = width_m;
    plane.texture = texture;
    render::BuildTexturePyramid(&plane);
    scene.planes.push_back(std::move(plane));
  }
  return scene;
}

}  // namespace radcal::fiducial::test
