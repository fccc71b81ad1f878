#include "radcal/render/render_scene.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "radcal/sim/random.hpp"

namespace radcal::render {
namespace {

// Texels per chessboard square: at 16 px per square (a 10 cm square 3 m from a 500 px lens) a
// texel is a quarter pixel, so the bilinear ramp across an edge is far narrower than a pixel.
constexpr int kTexelsPerSquare = 64;

// Random textures: the finest texel, and the largest side of a texture (memory stays below
// 16 MiB per plane).
constexpr double kFinestTexelM = 0.005;
constexpr int kMaxTextureSide = 4096;
// Octave block sizes of the random texture [m]: from the finest detail that a 500 px camera
// resolves 1.5 m away (2 cm = 7 px) to blobs that still fill a far wall.
constexpr double kBlockSizesM[] = {0.02, 0.04, 0.08, 0.16, 0.32, 0.64};

geometry::SE3<double> PlaneFrame(const Eigen::Vector3d& origin, const Eigen::Vector3d& x_axis,
                                 const Eigen::Vector3d& y_axis) {
  geometry::SE3<double> T;
  T.R.col(0) = x_axis;
  T.R.col(1) = y_axis;
  T.R.col(2) = x_axis.cross(y_axis);
  T.t = origin;
  return T;
}

// Sum of random gray blocks at each octave size (nearest-neighbour upsampled noise with a random
// phase), normalised to a fixed mean and contrast. Blocks give sharp L-shaped corners at every
// scale, which is what corner detectors and KLT want.
cv::Mat RandomTexture(double width_m, double height_m, sim::Random& rng) {
  const double texel_m =
      std::max(kFinestTexelM, std::max(width_m, height_m) / static_cast<double>(kMaxTextureSide));
  const int cols = std::max(1, static_cast<int>(std::lround(width_m / texel_m)));
  const int rows = std::max(1, static_cast<int>(std::lround(height_m / texel_m)));
  cv::Mat sum(rows, cols, CV_32F, cv::Scalar(0.0));
  for (double block_m : kBlockSizesM) {
    const int block = std::max(1, static_cast<int>(std::lround(block_m / texel_m)));
    const int small_cols = cols / block + 2;
    const int small_rows = rows / block + 2;
    cv::Mat small(small_rows, small_cols, CV_32F);
    for (int r = 0; r < small_rows; ++r) {
      float* row = small.ptr<float>(r);
      for (int c = 0; c < small_cols; ++c) row[c] = static_cast<float>(rng.Uniform(-1.0, 1.0));
    }
    cv::Mat big;
    cv::resize(small, big, cv::Size(small_cols * block, small_rows * block), 0.0, 0.0,
               cv::INTER_NEAREST);
    const int offset_x = static_cast<int>(rng.Index(static_cast<std::size_t>(block)));
    const int offset_y = static_cast<int>(rng.Index(static_cast<std::size_t>(block)));
    sum += big(cv::Rect(offset_x, offset_y, cols, rows));
  }
  cv::Scalar mean;
  cv::Scalar stddev;
  cv::meanStdDev(sum, mean, stddev);
  // 128 +- 55 gray levels per standard deviation; the tails clip at 10 and 245.
  cv::Mat texture;
  const double gain = 55.0 / std::max(stddev[0], 1e-6);
  sum.convertTo(texture, CV_8U, gain, 128.0 - gain * mean[0]);
  cv::max(texture, 10, texture);
  cv::min(texture, 245, texture);
  return texture;
}

TexturedPlane RandomPlane(const geometry::SE3<double>& T_w_plane, double width_m, double height_m,
                          sim::Random rng) {
  TexturedPlane plane;
  plane.T_w_plane = T_w_plane;
  plane.width_m = width_m;
  plane.height_m = height_m;
  plane.texture = RandomTexture(width_m, height_m, rng);
  BuildTexturePyramid(&plane);
  return plane;
}

}  // namespace

RenderScene CheckerboardScene(const sim::CheckerboardOptions& board,
                              const geometry::SE3<double>& T_w_board) {
  assert(board.squares_x >= 2 && board.squares_y >= 2 && board.square_size_m > 0.0);
  const double s = board.square_size_m;
  // Texture squares A = 0 .. squares_x + 1 with the border at A = 0 and squares_x + 1; board square
  // a = A - 1 spans [(a - 1) s, a s] in the board frame, so the texture starts at x = -2 s.
  const int squares_x = board.squares_x + 2;
  const int squares_y = board.squares_y + 2;
  cv::Mat texture(squares_y * kTexelsPerSquare, squares_x * kTexelsPerSquare, CV_8UC1,
                  cv::Scalar(kCheckerboardLight));
  for (int b = 1; b <= board.squares_y; ++b) {
    for (int a = 1; a <= board.squares_x; ++a) {
      // Board square (a - 1, b - 1) is dark when its indices sum to an even number.
      if ((a + b) % 2 != 0) continue;
      texture(
          cv::Rect(a * kTexelsPerSquare, b * kTexelsPerSquare, kTexelsPerSquare, kTexelsPerSquare))
          .setTo(kCheckerboardDark);
    }
  }
  geometry::SE3<double> T_board_plane;
  T_board_plane.t = Eigen::Vector3d(-2.0 * s, -2.0 * s, 0.0);

  TexturedPlane plane;
  plane.T_w_plane = T_w_board * T_board_plane;
  plane.width_m = squares_x * s;
  plane.height_m = squares_y * s;
  plane.texture = texture;
  BuildTexturePyramid(&plane);
  RenderScene scene;
  scene.planes.push_back(std::move(plane));
  return scene;
}

RenderScene TexturedRoomScene(double size_x_m, double size_y_m, double size_z_m,
                              std::uint64_t seed) {
  return TexturedRoomScene(
      Eigen::AlignedBox3d(Eigen::Vector3d::Zero(), Eigen::Vector3d(size_x_m, size_y_m, size_z_m)),
      seed);
}

RenderScene TexturedRoomScene(const Eigen::AlignedBox3d& bounds_w, std::uint64_t seed) {
  assert(!bounds_w.isEmpty());
  const Eigen::Vector3d lo = bounds_w.min();
  const Eigen::Vector3d size = bounds_w.sizes();
  const Eigen::Vector3d ex = Eigen::Vector3d::UnitX();
  const Eigen::Vector3d ey = Eigen::Vector3d::UnitY();
  const Eigen::Vector3d ez = Eigen::Vector3d::UnitZ();
  const sim::Random rng(seed);
  RenderScene scene;
  // Floor and ceiling span x and y; the walls y = lo/hi span x and z; the walls x = lo/hi span y
  // and z. Each plane draws from its own stream.
  scene.planes.push_back(RandomPlane(PlaneFrame(lo, ex, ey), size.x(), size.y(), rng.Fork(0)));
  scene.planes.push_back(
      RandomPlane(PlaneFrame(lo + size.z() * ez, ex, ey), size.x(), size.y(), rng.Fork(1)));
  scene.planes.push_back(RandomPlane(PlaneFrame(lo, ex, ez), size.x(), size.z(), rng.Fork(2)));
  scene.planes.push_back(
      RandomPlane(PlaneFrame(lo + size.y() * ey, ex, ez), size.x(), size.z(), rng.Fork(3)));
  scene.planes.push_back(RandomPlane(PlaneFrame(lo, ey, ez), size.y(), size.z(), rng.Fork(4)));
  scene.planes.push_back(
      RandomPlane(PlaneFrame(lo + size.x() * ex, ey, ez), size.y(), size.z(), rng.Fork(5)));
  return scene;
}

RenderScene TexturedGroundScene(double size_m, std::uint64_t seed) {
  assert(size_m > 0.0);
  const Eigen::Vector3d origin(-0.5 * size_m, -0.5 * size_m, 0.0);
  RenderScene scene;
  scene.planes.push_back(
      RandomPlane(PlaneFrame(origin, Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY()), size_m,
                  size_m, sim::Random(seed).Fork(0)));
  return scene;
}

}  // namespace radcal::render
