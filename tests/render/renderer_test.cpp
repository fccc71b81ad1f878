#include "radcal/render/renderer.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>
#include <vector>

#include "radcal/geometry/so3.hpp"
#include "radcal/render/render_scene.hpp"
#include "radcal/sim/random.hpp"
#include "radcal/sim/scenario.hpp"

namespace radcal::render {
namespace {

using geometry::SE3;

camera::CameraModel PinholeCamera() {
  camera::CameraModel camera;
  camera.width_px = 640;
  camera.height_px = 480;
  camera.fx_px = 500.0;
  camera.fy_px = 500.0;
  camera.cx_px = 319.5;
  camera.cy_px = 239.5;
  return camera;
}

// EuRoC's radtan coefficients on the 640 x 480 pinhole: ~40 px of barrel distortion in the corners.
camera::CameraModel DistortedCamera() {
  camera::CameraModel camera = PinholeCamera();
  camera.distortion = camera::DistortionModel::kRadialTangential;
  camera.distortion_coefficients = {-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05};
  return camera;
}

// A camera at `position` looking along `forward` with image y down along -`up`.
SE3<double> LookAt(const Eigen::Vector3d& position, const Eigen::Vector3d& forward,
                   const Eigen::Vector3d& up) {
  SE3<double> T_wc;
  const Eigen::Vector3d z = forward.normalized();
  const Eigen::Vector3d x = z.cross(up).normalized();  // image x = right
  const Eigen::Vector3d y = z.cross(x);                // image y = down
  T_wc.R.col(0) = x;
  T_wc.R.col(1) = y;
  T_wc.R.col(2) = z;
  T_wc.t = position;
  return T_wc;
}

TexturedPlane UniformPlane(const SE3<double>& T_w_plane, double size_m, std::uint8_t gray) {
  TexturedPlane plane;
  plane.T_w_plane = T_w_plane;
  plane.width_m = size_m;
  plane.height_m = size_m;
  plane.texture = cv::Mat(16, 16, CV_8UC1, cv::Scalar(gray));
  return plane;
}

// The camera at the origin looks along +z of the world.
SE3<double> Forward() {
  return SE3<double>::Identity();
}

// A plane facing the camera, centred on its optical axis at depth z.
SE3<double> FrontoParallel(double size_m, double z_m) {
  SE3<double> T;
  T.t = Eigen::Vector3d(-0.5 * size_m, -0.5 * size_m, z_m);
  return T;
}

TEST(RendererTest, RaysThatMissEveryPlaneSeeTheBackground) {
  RenderScene scene;
  scene.background = 77;
  scene.planes.push_back(UniformPlane(FrontoParallel(1.0, -2.0), 1.0, 200));  // behind the camera
  const cv::Mat image = RenderImage(scene, PinholeCamera(), Forward(), RenderOptions{});
  ASSERT_EQ(image.type(), CV_8UC1);
  ASSERT_EQ(image.size(), cv::Size(640, 480));
  EXPECT_EQ(cv::countNonZero(image != 77), 0);
}

TEST(RendererTest, ANearerPlaneHidesAFartherOne) {
  RenderScene scene;
  scene.planes.push_back(UniformPlane(FrontoParallel(100.0, 10.0), 100.0, 50));
  scene.planes.push_back(UniformPlane(FrontoParallel(1.0, 2.0), 1.0, 220));
  for (const camera::CameraModel& camera : {PinholeCamera(), DistortedCamera()}) {
    const cv::Mat image = RenderImage(scene, camera, Forward(), RenderOptions{});
    // The near square spans +-0.5 m at 2 m: +-125 px around the centre for the pinhole.
    EXPECT_EQ(image.at<std::uint8_t>(240, 320), 220);
    EXPECT_EQ(image.at<std::uint8_t>(10, 10), 50);
    EXPECT_EQ(image.at<std::uint8_t>(470, 630), 50);
  }
  // The same scene with the planes listed the other way round renders the same image.
  std::swap(scene.planes[0], scene.planes[1]);
  const cv::Mat swapped = RenderImage(scene, PinholeCamera(), Forward(), RenderOptions{});
  std::swap(scene.planes[0], scene.planes[1]);
  EXPECT_EQ(cv::countNonZero(swapped != RenderImage(scene, PinholeCamera(), Forward(), {})), 0);
}

TEST(RendererTest, BoxFilterPutsAStraightEdgeAtItsSubPixelPosition) {
  // A fronto-parallel plane 1 m away whose left half is dark (0) and right half light (240); the
  // edge at x = 0.1234 m projects to u = 319.5 + 500 * 0.1234 = 381.2 px. With 8 x 8 samples the
  // pixel straddling it averages the covered fraction to 1/8 of a pixel per sample column, so the
  // edge found from the row's total intensity is within 1/16 px of the truth, plus 8-bit rounding
  // (0.5 / 240 px per pixel).
  TexturedPlane plane;
  plane.T_w_plane.t = Eigen::Vector3d(0.1234 - 2.0, -2.0, 1.0);
  plane.width_m = 4.0;
  plane.height_m = 4.0;
  // 1 mm texels: the bilinear ramp between the last dark and the first light texel centre is
  // half a pixel wide and symmetric about the edge, so it moves the total intensity not at all.
  plane.texture = cv::Mat(4, 4000, CV_8UC1, cv::Scalar(0));
  plane.texture.colRange(2000, 4000).setTo(240);
  RenderScene scene;
  scene.planes.push_back(plane);
  RenderOptions options;
  options.supersampling = 8;
  const cv::Mat image = RenderImage(scene, PinholeCamera(), Forward(), options);
  const cv::Mat row = image.row(240);
  double light_px = 0.0;
  for (int u = 0; u < 640; ++u) light_px += row.at<std::uint8_t>(0, u) / 240.0;
  // Pixels cover [u - 1/2, u + 1/2); the light part starts at the edge and runs to 639.5.
  const double edge_px = 639.5 - light_px;
  EXPECT_NEAR(edge_px, 319.5 + 500.0 * 0.1234, 1.0 / 16.0 + 0.01);
}

TEST(RendererTest, NoiseHasTheRequestedSigmaAndFollowsTheSeed) {
  RenderScene scene;
  scene.planes.push_back(UniformPlane(FrontoParallel(100.0, 5.0), 100.0, 120));
  RenderOptions options;
  options.supersampling = 1;
  options.noise_sigma_gray = 3.0;
  options.noise_seed = 7;
  const cv::Mat a = RenderImage(scene, PinholeCamera(), Forward(), options);
  const cv::Mat b = RenderImage(scene, PinholeCamera(), Forward(), options);
  EXPECT_EQ(cv::countNonZero(a != b), 0);
  options.noise_seed = 8;
  const cv::Mat c = RenderImage(scene, PinholeCamera(), Forward(), options);
  EXPECT_GT(cv::countNonZero(a != c), 100000);

  cv::Scalar mean;
  cv::Scalar stddev;
  cv::meanStdDev(a, mean, stddev);
  // Rounding to integers adds variance 1/12. With 307200 samples the standard error of the
  // standard deviation is sigma / sqrt(2 N) = 0.004; 0.03 is over 7 of them, and of the mean
  // sigma / sqrt(N) = 0.005.
  EXPECT_NEAR(stddev[0], std::sqrt(9.0 + 1.0 / 12.0), 0.03);
  EXPECT_NEAR(mean[0], 120.0, 0.03);
}

TEST(RendererTest, RendererAndRenderImageAgree) {
  const RenderScene room = TexturedRoomScene(6.0, 5.0, 3.0, 11);
  const SE3<double> T_wc = LookAt(Eigen::Vector3d(2.0, 2.5, 1.5), Eigen::Vector3d(1.0, 0.3, -0.1),
                                  Eigen::Vector3d::UnitZ());
  RenderOptions options;
  options.supersampling = 2;
  const Renderer renderer(DistortedCamera(), 2);
  EXPECT_EQ(cv::countNonZero(renderer.Render(room, T_wc, options) !=
                             RenderImage(room, DistortedCamera(), T_wc, options)),
            0);
}

TEST(RendererTest, RayDistanceFindsTheNearestPlaneInsideItsRectangle) {
  RenderScene scene;
  scene.planes.push_back(UniformPlane(FrontoParallel(1.0, 2.0), 1.0, 220));
  scene.planes.push_back(UniformPlane(FrontoParallel(100.0, 10.0), 100.0, 50));
  EXPECT_NEAR(*RayDistance(scene, Forward(), Eigen::Vector3d::UnitZ()), 2.0, 1e-12);
  const Eigen::Vector3d oblique = Eigen::Vector3d(1.0, 0.0, 1.0).normalized();
  EXPECT_NEAR(*RayDistance(scene, Forward(), oblique), 10.0 * std::sqrt(2.0), 1e-12);
  EXPECT_FALSE(RayDistance(scene, Forward(), -Eigen::Vector3d::UnitZ()));
}

// ---- chessboard ---------------------------------------------------------------------------------

struct ChessboardView {
  camera::CameraModel camera;
  SE3<double> T_w_board;  // the camera is at the world origin looking along +z
};

// RMS and worst distance [px] between the corners found by cv::findChessboardCornersSB and the
// projections of sim::CheckerboardCorners, each detected corner matched to its nearest projection.
void ExpectCornersOnTheTrueProjections(const ChessboardView& view, double noise_sigma_gray) {
  sim::CheckerboardOptions board;  // the simulator's 12 x 10 squares of 9.9 cm
  const RenderScene scene = CheckerboardScene(board, view.T_w_board);
  RenderOptions options;
  options.supersampling = 3;
  options.noise_sigma_gray = noise_sigma_gray;
  const cv::Mat image = RenderImage(scene, view.camera, SE3<double>::Identity(), options);

  const cv::Size pattern(board.squares_x - 1, board.squares_y - 1);
  std::vector<cv::Point2f> detected;
  ASSERT_TRUE(cv::findChessboardCornersSB(image, pattern, detected,
                                          cv::CALIB_CB_EXHAUSTIVE | cv::CALIB_CB_ACCURACY));
  const std::vector<Eigen::Vector3d> corners = sim::CheckerboardCorners(board, board.square_size_m);
  ASSERT_EQ(detected.size(), corners.size());
  std::vector<Eigen::Vector2d> truth;
  for (const Eigen::Vector3d& p_board : corners) {
    truth.push_back(*view.camera.Project(view.T_w_board * p_board));
  }
  double sum_sq = 0.0;
  double worst = 0.0;
  std::vector<bool> used(truth.size(), false);
  for (const cv::Point2f& d : detected) {
    std::size_t best = 0;
    double best_px = 1e9;
    for (std::size_t i = 0; i < truth.size(); ++i) {
      const double e = (truth[i] - Eigen::Vector2d(d.x, d.y)).norm();
      if (e < best_px) {
        best_px = e;
        best = i;
      }
    }
    EXPECT_FALSE(used[best]) << "two detections on one corner";
    used[best] = true;
    sum_sq += best_px * best_px;
    worst = std::max(worst, best_px);
  }
  const double rms_px = std::sqrt(sum_sq / static_cast<double>(detected.size()));
  std::printf("findChessboardCornersSB: rms %.4f px, worst %.4f px (noise %.1f gray)\n", rms_px,
              worst, noise_sigma_gray);
  // The rendered edges are exact to 0.01 px (ChessboardEdgesAreWhereTheProjectedCornersSayTest);
  // what remains is the detector's own pixel locking, a bias towards pixel centres that depends
  // on each corner's sub-pixel phase: measured up to 0.27 px for single corners and 0.025-0.072 px
  // RMS over a board on these views, with or without noise and blur.
  EXPECT_LT(rms_px, 0.1);
  EXPECT_LT(worst, 0.3);
}

SE3<double> TiltedBoard(double distance_m, double tilt_rad) {
  sim::CheckerboardOptions board;
  SE3<double> T_w_board;
  T_w_board.R = geometry::ExpSO3<double>(Eigen::Vector3d(0.3 * tilt_rad, tilt_rad, 0.1));
  // Put the board centre on the optical axis at distance_m.
  const Eigen::Vector3d centre_board(0.5 * (board.squares_x - 2) * board.square_size_m,
                                     0.5 * (board.squares_y - 2) * board.square_size_m, 0.0);
  T_w_board.t = Eigen::Vector3d(0.0, 0.0, distance_m) - T_w_board.R * centre_board;
  return T_w_board;
}

TEST(RendererTest, ChessboardCornersLandOnTheSimulatorsCornersPinhole) {
  ExpectCornersOnTheTrueProjections({PinholeCamera(), TiltedBoard(2.0, 0.35)}, 0.0);
  ExpectCornersOnTheTrueProjections({PinholeCamera(), TiltedBoard(3.0, -0.5)}, 2.0);
}

TEST(RendererTest, ChessboardCornersLandOnTheSimulatorsCornersDistorted) {
  ExpectCornersOnTheTrueProjections({DistortedCamera(), TiltedBoard(1.6, 0.3)}, 0.0);
  ExpectCornersOnTheTrueProjections({DistortedCamera(), TiltedBoard(2.5, -0.4)}, 2.0);
}

TEST(RendererTest, ChessboardEdgesAreWhereTheProjectedCornersSay) {
  // Independent of any detector: between two vertically adjacent inner corners the column edge is
  // the straight image segment joining their projections (pinhole). Along one image row a box
  // filtered straight edge has a total intensity that puts it exactly at its crossing of the row
  // centre, so summing the normalised intensity over +-6 px locates it. Error budget: 8 x 8
  // samples quantise each sample row's crossing to 1/8 px, but the bilinear texel ramp (0.4 px)
  // interpolates between samples; 8-bit rounding adds at most 13 x 0.5 / 215 = 0.03 px and
  // typically a tenth of that. 0.03 px bounds it.
  sim::CheckerboardOptions board;
  const SE3<double> T_w_board = TiltedBoard(2.0, 0.35);
  const RenderScene scene = CheckerboardScene(board, T_w_board);
  const camera::CameraModel camera = PinholeCamera();
  RenderOptions options;
  options.supersampling = 8;
  const cv::Mat image = RenderImage(scene, camera, SE3<double>::Identity(), options);
  const std::vector<Eigen::Vector3d> corners = sim::CheckerboardCorners(board, board.square_size_m);
  const int columns = board.squares_x - 1;
  double worst_px = 0.0;
  int edges = 0;
  for (int j = 0; j + 1 < board.squares_y - 1; ++j) {
    for (int i = 0; i < columns; ++i) {
      const Eigen::Vector2d p = *camera.Project(T_w_board * corners[j * columns + i]);
      const Eigen::Vector2d q = *camera.Project(T_w_board * corners[(j + 1) * columns + i]);
      const int row = static_cast<int>(std::lround(0.5 * (p.y() + q.y())));
      const double crossing = p.x() + (row - p.y()) * (q.x() - p.x()) / (q.y() - p.y());
      const int first = static_cast<int>(std::lround(crossing)) - 6;
      const int last = first + 12;
      const bool dark_to_light = image.at<std::uint8_t>(row, first) < 128;
      double on_far_side_px = 0.0;  // pixels' worth of the far side's colour in the window
      for (int u = first; u <= last; ++u) {
        const double light = (image.at<std::uint8_t>(row, u) - kCheckerboardDark) /
                             static_cast<double>(kCheckerboardLight - kCheckerboardDark);
        on_far_side_px += dark_to_light ? light : 1.0 - light;
      }
      const double edge_px = last + 0.5 - on_far_side_px;
      worst_px = std::max(worst_px, std::abs(edge_px - crossing));
      ++edges;
    }
  }
  std::printf("chessboard edges: worst %.4f px over %d edges\n", worst_px, edges);
  EXPECT_EQ(edges, 8 * 11);
  EXPECT_LT(worst_px, 0.03);
}

// ---- textured room and ground ------------------------------------------------------------------

std::vector<cv::Point2f> Corners(const cv::Mat& image) {
  std::vector<cv::Point2f> corners;
  cv::goodFeaturesToTrack(image, corners, 1000, 0.01, 8.0);
  return corners;
}

TEST(RendererTest, EveryViewFromInsideTheRoomIsCornerRich) {
  const Eigen::AlignedBox3d bounds(Eigen::Vector3d(-4.0, -3.0, 0.0),
                                   Eigen::Vector3d(7.0, 5.0, 3.0));
  RenderScene room = TexturedRoomScene(bounds, 3);
  // Textures stay within [10, 245]: a background of 0 shows every ray that misses.
  room.background = 0;
  sim::Random rng(5);
  RenderOptions options;
  options.supersampling = 2;
  std::size_t fewest = 1000;
  for (int view = 0; view < 16; ++view) {
    // Anywhere at least 1.5 m (the simulator's clearance) from the walls, any orientation.
    const Eigen::Vector3d position(rng.Uniform(-2.5, 5.5), rng.Uniform(-1.5, 3.5),
                                   rng.Uniform(1.0, 2.0));
    SE3<double> T_wc;
    T_wc.R = rng.Rotation();
    T_wc.t = position;
    const cv::Mat image = RenderImage(room, DistortedCamera(), T_wc, options);
    // Inside a closed room every ray hits a wall.
    EXPECT_EQ(cv::countNonZero(image == room.background), 0) << view;
    fewest = std::min(fewest, Corners(image).size());
  }
  std::printf("fewest corners in a room view: %zu\n", fewest);
  EXPECT_GE(fewest, 300u);
}

// Median distance [px] between KLT tracks from view a to view b and the true image motion of the
// tracked points (their depth from RayDistance, projected into b).
double MedianKltErrorPx(const RenderScene& scene, const camera::CameraModel& camera,
                        const SE3<double>& T_wa, const SE3<double>& T_wb, std::size_t* tracked) {
  RenderOptions options;
  options.supersampling = 2;
  options.noise_sigma_gray = 1.0;
  const cv::Mat a = RenderImage(scene, camera, T_wa, options);
  options.noise_seed = 2;
  const cv::Mat b = RenderImage(scene, camera, T_wb, options);
  const std::vector<cv::Point2f> features = Corners(a);
  std::vector<cv::Point2f> moved;
  std::vector<std::uint8_t> status;
  std::vector<float> error;
  cv::calcOpticalFlowPyrLK(a, b, features, moved, status, error, cv::Size(21, 21), 3);
  const SE3<double> T_bw = T_wb.Inverse();
  std::vector<double> errors;
  for (std::size_t i = 0; i < features.size(); ++i) {
    if (status[i] == 0) continue;
    const std::optional<Eigen::Vector3d> bearing =
        camera.Bearing(Eigen::Vector2d(features[i].x, features[i].y));
    if (!bearing) continue;
    const std::optional<double> range = RayDistance(scene, T_wa, *bearing);
    if (!range) continue;
    const std::optional<Eigen::Vector2d> expected =
        camera.Project(T_bw * (T_wa * (*range * *bearing)));
    if (!expected) continue;
    // Tracks that leave the image cannot be checked.
    if (expected->x() < 10 || expected->y() < 10 || expected->x() > camera.width_px - 11 ||
        expected->y() > camera.height_px - 11) {
      continue;
    }
    errors.push_back((*expected - Eigen::Vector2d(moved[i].x, moved[i].y)).norm());
  }
  *tracked = errors.size();
  if (errors.empty()) return 1e9;
  std::nth_element(errors.begin(), errors.begin() + errors.size() / 2, errors.end());
  return errors[errors.size() / 2];
}

TEST(RendererTest, KltTracksBetweenTwoRoomViewsFollowTheGeometry) {
  const RenderScene room = TexturedRoomScene(8.0, 6.0, 3.0, 21);
  for (const camera::CameraModel& camera : {PinholeCamera(), DistortedCamera()}) {
    const SE3<double> T_wa = LookAt(Eigen::Vector3d(2.0, 2.0, 1.4),
                                    Eigen::Vector3d(1.0, 0.6, -0.15), Eigen::Vector3d::UnitZ());
    SE3<double> motion;  // 6 cm sideways and forward, 2 degrees of yaw and a little roll
    motion.R = geometry::ExpSO3<double>(Eigen::Vector3d(0.01, 0.035, 0.02));
    motion.t = Eigen::Vector3d(0.05, -0.01, 0.03);
    const SE3<double> T_wb = T_wa * motion;
    std::size_t tracked = 0;
    const double median_px = MedianKltErrorPx(room, camera, T_wa, T_wb, &tracked);
    std::printf("KLT in the room: median error %.4f px over %zu tracks\n", median_px, tracked);
    EXPECT_GE(tracked, 200u);
    EXPECT_LT(median_px, 0.3);
  }
}

TEST(RendererTest, GroundPlaneIsCornerRichAndTrackable) {
  const RenderScene ground = TexturedGroundScene(60.0, 4);
  // A car camera 1.2 m above the ground, pitched 15 degrees down, driving 10 cm forward.
  const SE3<double> T_wa = LookAt(Eigen::Vector3d(0.0, 0.0, 1.2), Eigen::Vector3d(1.0, 0.0, -0.27),
                                  Eigen::Vector3d::UnitZ());
  SE3<double> T_wb = T_wa;
  T_wb.t += Eigen::Vector3d(0.1, 0.0, 0.0);
  std::size_t tracked = 0;
  const double median_px = MedianKltErrorPx(ground, PinholeCamera(), T_wa, T_wb, &tracked);
  std::printf("KLT on the ground: median error %.4f px over %zu tracks\n", median_px, tracked);
  EXPECT_GE(tracked, 200u);
  EXPECT_LT(median_px, 0.3);
}

TEST(RendererTest, TheSimulatorsRoomRendersAlongItsCameraTrajectory) {
  sim::ScenarioOptions options =
      sim::ScenarioOptions::ForProfile(sim::TrajectoryProfile::kHandheld, 9);
  options.duration_s = 10.0;
  const sim::Scenario scenario = sim::GenerateScenario(options);
  ASSERT_EQ(scenario.scene.kind, sim::SceneKind::kRoom);
  RenderScene room = TexturedRoomScene(scenario.scene.bounds_s, 9);
  room.background = 0;  // no texel is darker than 10
  RenderOptions render_options;
  render_options.supersampling = 2;
  const Renderer renderer(PinholeCamera(), 2);
  std::size_t fewest = 1000;
  for (std::size_t j = 0; j < scenario.camera_poses.size(); j += 50) {
    const SE3<double> T_sc = scenario.rig.CameraState(scenario.camera_poses[j].stamp).T_sx;
    ASSERT_TRUE(scenario.scene.bounds_s.contains(T_sc.t));
    const cv::Mat image = renderer.Render(room, T_sc, render_options);
    EXPECT_EQ(cv::countNonZero(image == room.background), 0) << j;
    fewest = std::min(fewest, Corners(image).size());
  }
  std::printf("fewest corners along the simulated trajectory: %zu\n", fewest);
  EXPECT_GE(fewest, 300u);
}

}  // namespace
}  // namespace radcal::render
