#include "radcal/render/renderer.hpp"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

namespace radcal::render {
namespace {

constexpr int kTileSidePx = 8;
// Hits closer than this along a ray are the camera sitting on a plane, not a surface in view [m].
constexpr float kNearestHitM = 1e-4f;

// One plane seen from the current camera pose, in float for the per-ray loop. With b a unit ray in
// the camera frame, the ray meets the plane at lambda = d / (n . b) and the texel coordinates of
// the hit (level 0, texel centres at integers) are tu = lambda (a_u . b) + b_u, likewise tv.
struct PlaneInCamera {
  Eigen::Vector3f n;
  float d = 0.0f;
  Eigen::Vector3f a_u;
  float b_u = 0.0f;
  Eigen::Vector3f a_v;
  float b_v = 0.0f;
  // Squared level-0 texels per metre (product of the two axes): converts a squared footprint.
  float texels_per_m_sq = 0.0f;
  // The rectangle is [-1/2, cols - 1/2) x [-1/2, rows - 1/2) in texel-centre coordinates.
  float tu_end = 0.0f;
  float tv_end = 0.0f;
  // Unit normals of the four side faces of the cone of rays through the rectangle, pointing in.
  std::array<Eigen::Vector3f, 4> side;
  std::array<bool, 4> side_valid{};
  const TexturedPlane* plane = nullptr;
};

struct Hit {
  float lambda = std::numeric_limits<float>::infinity();
  float tu = 0.0f;
  float tv = 0.0f;
  float cos_incidence = 1.0f;
  const PlaneInCamera* plane = nullptr;
};

std::vector<PlaneInCamera> PlanesInCamera(const RenderScene& scene,
                                          const geometry::SE3<double>& T_wc) {
  const geometry::SE3<double> T_cw = T_wc.Inverse();
  std::vector<PlaneInCamera> planes;
  planes.reserve(scene.planes.size());
  for (const TexturedPlane& plane : scene.planes) {
    assert(plane.texture.type() == CV_8UC1 && !plane.texture.empty());
    assert(plane.width_m > 0.0 && plane.height_m > 0.0);
    const Eigen::Vector3d o = T_cw * plane.T_w_plane.t;
    const Eigen::Vector3d ex = T_cw.R * plane.T_w_plane.R.col(0);
    const Eigen::Vector3d ey = T_cw.R * plane.T_w_plane.R.col(1);
    const Eigen::Vector3d n = T_cw.R * plane.T_w_plane.R.col(2);
    const double d = n.dot(o);
    // The camera centre on the plane: it sees the plane edge-on, as a line of zero width.
    if (std::abs(d) < 1e-9) continue;
    const double u_per_m = plane.texture.cols / plane.width_m;
    const double v_per_m = plane.texture.rows / plane.height_m;
    PlaneInCamera p;
    p.n = n.cast<float>();
    p.d = static_cast<float>(d);
    p.a_u = (u_per_m * ex).cast<float>();
    p.b_u = static_cast<float>(-u_per_m * ex.dot(o) - 0.5);
    p.a_v = (v_per_m * ey).cast<float>();
    p.b_v = static_cast<float>(-v_per_m * ey.dot(o) - 0.5);
    p.texels_per_m_sq = static_cast<float>(u_per_m * v_per_m);
    p.tu_end = static_cast<float>(plane.texture.cols) - 0.5f;
    p.tv_end = static_cast<float>(plane.texture.rows) - 0.5f;
    const std::array<Eigen::Vector3d, 4> corners = {o, o + plane.width_m * ex,
                                                    o + plane.width_m * ex + plane.height_m * ey,
                                                    o + plane.height_m * ey};
    const Eigen::Vector3d centre = 0.25 * (corners[0] + corners[1] + corners[2] + corners[3]);
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector3d& a = corners[static_cast<std::size_t>(k)];
      const Eigen::Vector3d& b = corners[static_cast<std::size_t>((k + 1) % 4)];
      Eigen::Vector3d m = a.cross(b);
      const double norm = m.norm();
      // A side face through the camera centre has no direction; dropping it only culls less.
      if (!(norm > 1e-12 * a.norm() * b.norm())) continue;
      m /= norm;
      if (m.dot(centre) < 0.0) m = -m;
      p.side[static_cast<std::size_t>(k)] = m.cast<float>();
      p.side_valid[static_cast<std::size_t>(k)] = true;
    }
    p.plane = &plane;
    planes.push_back(p);
  }
  return planes;
}

// True if no ray within `chord` of the unit `axis` can pass through the plane's rectangle: all of
// them lie outside one side face of its cone (|b - axis| <= chord bounds how far m . b can exceed
// m . axis for a unit normal m).
bool ConeMissesPlane(const PlaneInCamera& plane, const Eigen::Vector3f& axis, float chord) {
  // Slack for float round-off in the bearings and normals.
  constexpr float kSlack = 1e-5f;
  for (std::size_t k = 0; k < 4; ++k) {
    if (plane.side_valid[k] && plane.side[k].dot(axis) + chord + kSlack < 0.0f) return true;
  }
  return false;
}

float SampleBilinear(const cv::Mat& texture, float tu, float tv) {
  // tu, tv >= -1/2, so truncation after adding 1 is floor + 1 without a call to floor.
  const int u1 = static_cast<int>(tu + 1.0f);
  const int v1 = static_cast<int>(tv + 1.0f);
  const float wu = tu + 1.0f - static_cast<float>(u1);
  const float wv = tv + 1.0f - static_cast<float>(v1);
  const int last_u = texture.cols - 1;
  const int last_v = texture.rows - 1;
  const int ua = std::min(std::max(u1 - 1, 0), last_u);
  const int ub = std::min(u1, last_u);
  const std::size_t step = texture.step[0];
  const std::uint8_t* row_a =
      texture.data + static_cast<std::size_t>(std::min(std::max(v1 - 1, 0), last_v)) * step;
  const std::uint8_t* row_b = texture.data + static_cast<std::size_t>(std::min(v1, last_v)) * step;
  const float top = static_cast<float>(row_a[ua]) +
                    wu * (static_cast<float>(row_a[ub]) - static_cast<float>(row_a[ua]));
  const float bottom = static_cast<float>(row_b[ua]) +
                       wu * (static_cast<float>(row_b[ub]) - static_cast<float>(row_b[ua]));
  return top + wv * (bottom - top);
}

// Gray level of a hit, read at the pyramid level whose texel is about one sample's footprint.
float Shade(const Hit& hit, float sample_angle_sq) {
  const TexturedPlane& plane = *hit.plane->plane;
  // The sample's footprint on the plane grows with the distance and, on average over the two
  // axes, with 1 / sqrt(cos(incidence)); its square avoids the root: floor(log2(footprint)) is
  // floor(log2(footprint^2)) / 2.
  const float footprint_sq = hit.lambda * hit.lambda * sample_angle_sq *
                             hit.plane->texels_per_m_sq / std::max(hit.cos_incidence, 1e-6f);
  int level = footprint_sq >= 4.0f ? std::ilogb(footprint_sq) / 2 : 0;
  level = std::min(level, static_cast<int>(plane.pyramid.size()));
  if (level == 0) return SampleBilinear(plane.texture, hit.tu, hit.tv);
  const cv::Mat& texture = plane.pyramid[static_cast<std::size_t>(level - 1)];
  const float su = static_cast<float>(texture.cols) / static_cast<float>(plane.texture.cols);
  const float sv = static_cast<float>(texture.rows) / static_cast<float>(plane.texture.rows);
  return SampleBilinear(texture, (hit.tu + 0.5f) * su - 0.5f, (hit.tv + 0.5f) * sv - 0.5f);
}

}  // namespace

Renderer::Renderer(const camera::CameraModel& camera, int supersampling)
    : camera_(camera), supersampling_(supersampling) {
  assert(camera.IsValid(nullptr));
  assert(supersampling >= 1);
  const int ss = supersampling_;
  const std::size_t rays = static_cast<std::size_t>(camera.width_px) *
                           static_cast<std::size_t>(camera.height_px) *
                           static_cast<std::size_t>(ss * ss);
  ray_x_.reserve(rays);
  ray_y_.reserve(rays);
  ray_z_.reserve(rays);
  for (int y0 = 0; y0 < camera.height_px; y0 += kTileSidePx) {
    for (int x0 = 0; x0 < camera.width_px; x0 += kTileSidePx) {
      Tile tile;
      tile.x0_px = x0;
      tile.y0_px = y0;
      tile.width_px = std::min(kTileSidePx, camera.width_px - x0);
      tile.height_px = std::min(kTileSidePx, camera.height_px - y0);
      tile.first_ray = ray_x_.size();
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      for (int y = y0; y < y0 + tile.height_px; ++y) {
        for (int x = x0; x < x0 + tile.width_px; ++x) {
          for (int sy = 0; sy < ss; ++sy) {
            for (int sx = 0; sx < ss; ++sx) {
              // Sample centres of a regular ss x ss grid over the pixel [x - 1/2, x + 1/2).
              const Eigen::Vector2d pixel(x + (sx + 0.5) / ss - 0.5, y + (sy + 0.5) / ss - 0.5);
              const std::optional<Eigen::Vector3d> bearing = camera.Bearing(pixel);
              const Eigen::Vector3f b =
                  bearing ? bearing->cast<float>() : Eigen::Vector3f::Zero().eval();
              if (bearing) sum += *bearing;
              ray_x_.push_back(b.x());
              ray_y_.push_back(b.y());
              ray_z_.push_back(b.z());
            }
          }
        }
      }
      tile.axis = sum.norm() > 0.0 ? Eigen::Vector3f(sum.normalized().cast<float>())
                                   : Eigen::Vector3f::UnitZ();
      float chord = 0.0f;
      bool any_valid = false;
      for (std::size_t i = tile.first_ray; i < ray_x_.size(); ++i) {
        const Eigen::Vector3f b(ray_x_[i], ray_y_[i], ray_z_[i]);
        if (b.squaredNorm() == 0.0f) continue;
        any_valid = true;
        chord = std::max(chord, (b - tile.axis).norm());
      }
      // A tile without a single valid ray is culled against every plane by an impossible cone.
      tile.chord = any_valid ? chord : -10.0f;
      // Angular size of one sample from the bearings one pixel apart around the tile centre.
      const Eigen::Vector2d centre(x0 + 0.5 * (tile.width_px - 1), y0 + 0.5 * (tile.height_px - 1));
      const std::optional<Eigen::Vector3d> b0 = camera.Bearing(centre);
      const std::optional<Eigen::Vector3d> bu = camera.Bearing(centre + Eigen::Vector2d(1.0, 0.0));
      const std::optional<Eigen::Vector3d> bv = camera.Bearing(centre + Eigen::Vector2d(0.0, 1.0));
      const double pixel_angle_rad = (b0 && bu && bv)
                                         ? std::sqrt((*bu - *b0).norm() * (*bv - *b0).norm())
                                         : 1.0 / std::sqrt(camera.fx_px * camera.fy_px);
      tile.sample_angle_rad = static_cast<float>(pixel_angle_rad / ss);
      tiles_.push_back(tile);
    }
  }
}

cv::Mat Renderer::Render(const RenderScene& scene, const geometry::SE3<double>& T_wc,
                         const RenderOptions& options) const {
  assert(options.supersampling == supersampling_);
  const std::vector<PlaneInCamera> planes = PlanesInCamera(scene, T_wc);
  const int samples = supersampling_ * supersampling_;
  const float inverse_samples = 1.0f / static_cast<float>(samples);
  const float background = static_cast<float>(scene.background);

  cv::Mat mean(camera_.height_px, camera_.width_px, CV_32F);
  std::vector<const PlaneInCamera*> candidates;
  candidates.reserve(planes.size());
  for (const Tile& tile : tiles_) {
    candidates.clear();
    for (const PlaneInCamera& plane : planes) {
      if (!ConeMissesPlane(plane, tile.axis, tile.chord)) candidates.push_back(&plane);
    }
    const float sample_angle_sq = tile.sample_angle_rad * tile.sample_angle_rad;
    std::size_t ray = tile.first_ray;
    for (int y = tile.y0_px; y < tile.y0_px + tile.height_px; ++y) {
      float* out = mean.ptr<float>(y);
      for (int x = tile.x0_px; x < tile.x0_px + tile.width_px; ++x) {
        if (candidates.empty()) {
          out[x] = background;
          ray += static_cast<std::size_t>(samples);
          continue;
        }
        float sum = 0.0f;
        for (int s = 0; s < samples; ++s, ++ray) {
          const float bx = ray_x_[ray];
          const float by = ray_y_[ray];
          const float bz = ray_z_[ray];
          Hit hit;
          for (const PlaneInCamera* plane : candidates) {
            const float denom = plane->n.x() * bx + plane->n.y() * by + plane->n.z() * bz;
            const float lambda = plane->d / denom;
            // NaN (an invalid ray, 0/0) and negative or farther hits all fail this test.
            if (!(lambda > kNearestHitM && lambda < hit.lambda)) continue;
            const float tu =
                lambda * (plane->a_u.x() * bx + plane->a_u.y() * by + plane->a_u.z() * bz) +
                plane->b_u;
            const float tv =
                lambda * (plane->a_v.x() * bx + plane->a_v.y() * by + plane->a_v.z() * bz) +
                plane->b_v;
            if (!(tu >= -0.5f && tu < plane->tu_end && tv >= -0.5f && tv < plane->tv_end)) {
              continue;
            }
            hit.lambda = lambda;
            hit.tu = tu;
            hit.tv = tv;
            hit.cos_incidence = std::abs(denom);
            hit.plane = plane;
          }
          sum += hit.plane != nullptr ? Shade(hit, sample_angle_sq) : background;
        }
        out[x] = sum * inverse_samples;
      }
    }
  }

  if (options.blur_sigma_px > 0.0) {
    cv::GaussianBlur(mean, mean, cv::Size(0, 0), options.blur_sigma_px, options.blur_sigma_px,
                     cv::BORDER_REPLICATE);
  }
  if (options.noise_sigma_gray > 0.0) {
    cv::Mat noise(mean.size(), CV_32F);
    cv::RNG rng(options.noise_seed);
    rng.fill(noise, cv::RNG::NORMAL, 0.0, options.noise_sigma_gray);
    mean += noise;
  }
  cv::Mat image;
  mean.convertTo(image, CV_8U);  // rounds to nearest and saturates to [0, 255]
  return image;
}

cv::Mat RenderImage(const RenderScene& scene, const camera::CameraModel& camera,
                    const geometry::SE3<double>& T_wc, const RenderOptions& options) {
  thread_local std::optional<Renderer> renderer;
  if (!renderer || renderer->supersampling() != options.supersampling ||
      !(renderer->camera() == camera)) {
    renderer.emplace(camera, options.supersampling);
  }
  return renderer->Render(scene, T_wc, options);
}

std::optional<double> RayDistance(const RenderScene& scene, const geometry::SE3<double>& T_wc,
                                  const Eigen::Vector3d& bearing_c) {
  const Eigen::Vector3d origin_w = T_wc.t;
  const Eigen::Vector3d direction_w = T_wc.R * bearing_c;
  std::optional<double> nearest;
  for (const TexturedPlane& plane : scene.planes) {
    const Eigen::Vector3d n = plane.T_w_plane.R.col(2);
    const double denom = n.dot(direction_w);
    if (denom == 0.0) continue;
    const double lambda = n.dot(plane.T_w_plane.t - origin_w) / denom;
    if (!(lambda > static_cast<double>(kNearestHitM))) continue;
    if (nearest && lambda >= *nearest) continue;
    const Eigen::Vector3d p_plane = plane.T_w_plane.Inverse() * (origin_w + lambda * direction_w);
    if (p_plane.x() >= 0.0 && p_plane.x() < plane.width_m && p_plane.y() >= 0.0 &&
        p_plane.y() < plane.height_m) {
      nearest = lambda;
    }
  }
  return nearest;
}

}  // namespace radcal::render
