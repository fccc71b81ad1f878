// RenderScene: the textured planes a synthetic camera looks at, and the scenes the tests need.
//
// Three scenes cover the camera path:
//   CheckerboardScene   a chessboard for fiducial egomotion. Its first inner corner is the origin
//   of
//                       T_w_board, x along the columns, y along the rows, z = x cross y, exactly
//                       like sim::CheckerboardCorners and OpenCV's object points, so a rendered
//                       image and the simulator's corners agree to the renderer's accuracy. Around
//                       the squares_x x squares_y squares runs a white border one square wide,
//                       which chessboard detectors need to find the outer corners.
//   TexturedRoomScene   the inside of a box room: floor, ceiling and four walls, each covered with
//   a
//                       corner-rich random texture (sums of random gray blocks at octave sizes from
//                       2 cm to 64 cm plus fine grain), so that corner detectors find hundreds of
//                       features from 1 m to 15 m away and KLT has texture at every pyramid level.
//   TexturedGroundScene the same texture on a square ground plane, for vehicle-like trajectories.
//
// Rendering the simulator's camera sequence. The radar simulator's room (sim::Scene, kind kRoom)
// has walls, floor and ceiling on its axis-aligned bounds_s in the scene frame s, and the rig keeps
// at least RoomOptions::clearance_m (1.5 m) from them, so
//   const RenderScene room = TexturedRoomScene(scenario.scene.bounds_s, seed);
//   for (const StampedPose& pose : scenario.camera_poses) {
//     const geometry::SE3<double> T_sc = scenario.rig.CameraState(pose.stamp).T_sx;
//     cv::Mat image = RenderImage(room, camera, T_sc, options);
//   }
// renders the frame at each camera instant. The renderer's world is the scene frame s; the poses of
// scenario.camera_poses are T_wc = T_ws T_sc with positions divided by the scale, i.e. the
// trajectory a tracker should recover from these images up to its own world frame and scale. For
// the parking lot (kParkingLot), TexturedGroundScene(size, seed) spans [-size/2, size/2]^2 at z = 0
// of s and a size of twice the largest |x|, |y| of bounds_s covers it.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "radcal/geometry/se3.hpp"
#include "radcal/render/textured_plane.hpp"
#include "radcal/sim/camera_simulator.hpp"

namespace radcal::render {

struct RenderScene {
  std::vector<TexturedPlane> planes;
  /// Gray level of rays that hit no plane.
  std::uint8_t background = 128;
};

/// Gray levels of the chessboard's dark and light squares (the border is light). Kept off 0 and 255
/// so that Gaussian intensity noise is not clipped, which would bias the edges.
inline constexpr std::uint8_t kCheckerboardDark = 20;
inline constexpr std::uint8_t kCheckerboardLight = 235;

/// A board of board.squares_x x board.squares_y squares of board.square_size_m; the square whose
/// lower-right corner is the first inner corner is dark. board.distance_m and the noise fields are
/// not used.
RenderScene CheckerboardScene(const sim::CheckerboardOptions& board,
                              const geometry::SE3<double>& T_w_board);

/// A room [0, size_x] x [0, size_y] x [0, size_z] [m] in the world; the same seed gives the same
/// textures.
RenderScene TexturedRoomScene(double size_x_m, double size_y_m, double size_z_m,
                              std::uint64_t seed);
/// The room on the given bounds (e.g. sim::Scene::bounds_s).
RenderScene TexturedRoomScene(const Eigen::AlignedBox3d& bounds_w, std::uint64_t seed);

/// A ground plane [-size/2, size/2]^2 at z = 0, normal +z.
RenderScene TexturedGroundScene(double size_m, std::uint64_t seed);

}  // namespace radcal::render
