#include "radcal/sim/scene.hpp"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <numbers>

#include "radcal/core/result.hpp"

namespace radcal::sim {
namespace {

/// Scatterers spread uniformly over the parallelogram origin + a e1 + b e2, a, b in [0, 1].
void AddSurface(const Eigen::Vector3d& origin, const Eigen::Vector3d& e1, const Eigen::Vector3d& e2,
                double density_per_m2, double rcs_min, double rcs_max, Random& rng,
                std::vector<Scatterer>* out) {
  const double area = e1.cross(e2).norm();
  const auto n = static_cast<int>(std::lround(area * density_per_m2));
  for (int i = 0; i < n; ++i) {
    const double a = rng.Uniform01();
    const double b = rng.Uniform01();
    Scatterer s;
    s.p_s_m = origin + a * e1 + b * e2;
    s.rcs_dbsm = rng.Uniform(rcs_min, rcs_max);
    out->push_back(s);
  }
}

/// A box standing on the floor, centre (x, y), yaw about z; its four sides and top get scatterers,
/// and its top corners act as stronger corner reflectors.
void AddBox(const Eigen::Vector2d& center_xy, double yaw_rad, const Eigen::Vector3d& size_m,
            double base_z_m, double density_per_m2, double rcs_min, double rcs_max,
            double corner_rcs_dbsm, Random& rng, std::vector<Scatterer>* out) {
  const Eigen::Matrix3d R = Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d ex = R.col(0) * size_m.x();
  const Eigen::Vector3d ey = R.col(1) * size_m.y();
  const Eigen::Vector3d ez = Eigen::Vector3d::UnitZ() * size_m.z();
  const Eigen::Vector3d o =
      Eigen::Vector3d(center_xy.x(), center_xy.y(), base_z_m) - 0.5 * ex - 0.5 * ey;
  AddSurface(o, ex, ez, density_per_m2, rcs_min, rcs_max, rng, out);
  AddSurface(o + ey, ex, ez, density_per_m2, rcs_min, rcs_max, rng, out);
  AddSurface(o, ey, ez, density_per_m2, rcs_min, rcs_max, rng, out);
  AddSurface(o + ex, ey, ez, density_per_m2, rcs_min, rcs_max, rng, out);
  AddSurface(o + ez, ex, ey, density_per_m2, rcs_min, rcs_max, rng, out);
  const std::array<Eigen::Vector3d, 4> corners = {o + ez, o + ex + ez, o + ey + ez,
                                                  o + ex + ey + ez};
  for (const Eigen::Vector3d& corner : corners) out->push_back({corner, corner_rcs_dbsm});
}

Eigen::AlignedBox3d PathBounds(const ScenePath& path) {
  Eigen::AlignedBox3d box;
  path([&box](const Eigen::Vector3d& p) {
    box.extend(p);
    return true;
  });
  assert(!box.isEmpty());
  return box;
}

/// Whether some position of the path lies horizontally closer than `distance_m` to (x, y).
bool NearPath(const Eigen::Vector2d& xy, const ScenePath& path, double distance_m) {
  bool near = false;
  path([&](const Eigen::Vector3d& p) {
    near = (p.head<2>() - xy).norm() < distance_m;
    return !near;
  });
  return near;
}

}  // namespace

bool RoomOptions::IsValid(std::string* error) const {
  if (!(clearance_m > 0.0 && std::isfinite(clearance_m)))
    return Fail(error, "room.clearance_m must be > 0");
  if (!(max_extra_size_m >= 0.0 && std::isfinite(max_extra_size_m))) {
    return Fail(error, "room.max_extra_size_m must be >= 0");
  }
  if (!(min_height_m > 0.0 && max_height_m >= min_height_m && std::isfinite(max_height_m))) {
    return Fail(error, "room heights must satisfy 0 < min_height_m <= max_height_m");
  }
  if (!(surface_density_per_m2 > 0.0 && surface_density_per_m2 <= 100.0)) {
    return Fail(error, "room.surface_density_per_m2 must be in (0, 100]");
  }
  if (min_clutter_objects < 0 || max_clutter_objects < min_clutter_objects) {
    return Fail(error, "room clutter counts must satisfy 0 <= min <= max");
  }
  return true;
}

bool ParkingLotOptions::IsValid(std::string* error) const {
  if (!(margin_m > 0.0 && std::isfinite(margin_m)))
    return Fail(error, "parking_lot.margin_m must be > 0");
  if (!(clearance_m >= 0.0 && clearance_m < margin_m)) {
    return Fail(error, "parking_lot.clearance_m must be in [0, margin_m)");
  }
  if (parked_cars < 0 || poles < 0) return Fail(error, "parking_lot counts must be >= 0");
  if (!(ground_density_per_m2 >= 0.0 && ground_density_per_m2 <= 10.0)) {
    return Fail(error, "parking_lot.ground_density_per_m2 must be in [0, 10]");
  }
  if (!(wall_density_per_m2 >= 0.0 && wall_density_per_m2 <= 10.0)) {
    return Fail(error, "parking_lot.wall_density_per_m2 must be in [0, 10]");
  }
  if (!(wall_height_m > 0.0 && std::isfinite(wall_height_m))) {
    return Fail(error, "parking_lot.wall_height_m must be > 0");
  }
  return true;
}

ScenePath StoredPath(const std::vector<Eigen::Vector3d>& path_s) {
  return [&path_s](const PathVisitor& visit) {
    for (const Eigen::Vector3d& p : path_s) {
      if (!visit(p)) return;
    }
  };
}

Scene GenerateRoom(const RoomOptions& options, const ScenePath& path_s, Random& rng) {
  assert(options.IsValid(nullptr));
  const Eigen::AlignedBox3d path = PathBounds(path_s);
  Eigen::Vector3d lo;
  Eigen::Vector3d hi;
  for (int i = 0; i < 2; ++i) {
    lo[i] = path.min()[i] - options.clearance_m - rng.Uniform(0.0, options.max_extra_size_m);
    hi[i] = path.max()[i] + options.clearance_m + rng.Uniform(0.0, options.max_extra_size_m);
  }
  lo.z() = std::min(0.0, path.min().z() - options.clearance_m);
  hi.z() = std::max(lo.z() + rng.Uniform(options.min_height_m, options.max_height_m),
                    path.max().z() + options.clearance_m);

  Scene scene;
  scene.kind = SceneKind::kRoom;
  scene.bounds_s = Eigen::AlignedBox3d(lo, hi);
  const Eigen::Vector3d size = hi - lo;
  const Eigen::Vector3d ex(size.x(), 0.0, 0.0);
  const Eigen::Vector3d ey(0.0, size.y(), 0.0);
  const Eigen::Vector3d ez(0.0, 0.0, size.z());
  const double d = options.surface_density_per_m2;
  auto& out = scene.scatterers;
  AddSurface(lo, ex, ez, d, -12.0, 0.0, rng, &out);        // wall y = lo
  AddSurface(lo + ey, ex, ez, d, -12.0, 0.0, rng, &out);   // wall y = hi
  AddSurface(lo, ey, ez, d, -12.0, 0.0, rng, &out);        // wall x = lo
  AddSurface(lo + ex, ey, ez, d, -12.0, 0.0, rng, &out);   // wall x = hi
  AddSurface(lo, ex, ey, d, -15.0, -5.0, rng, &out);       // floor
  AddSurface(lo + ez, ex, ey, d, -15.0, -5.0, rng, &out);  // ceiling

  // Furniture stands along the walls, outside the path's bounding box grown by half a metre.
  const int n_objects = options.min_clutter_objects +
                        static_cast<int>(rng.Index(static_cast<std::size_t>(
                            options.max_clutter_objects - options.min_clutter_objects + 1)));
  Eigen::AlignedBox2d keep_out(path.min().head<2>() - Eigen::Vector2d::Constant(0.5),
                               path.max().head<2>() + Eigen::Vector2d::Constant(0.5));
  int placed = 0;
  for (int attempt = 0; attempt < 50 * n_objects && placed < n_objects; ++attempt) {
    // One draw per statement: the order of evaluation of function arguments is unspecified.
    Eigen::Vector3d box_size;
    box_size.x() = rng.Uniform(0.4, 1.8);
    box_size.y() = rng.Uniform(0.4, 1.0);
    box_size.z() = rng.Uniform(0.5, std::min(2.0, size.z() - 0.3));
    const double half_diag = 0.5 * box_size.head<2>().norm();
    const double x = rng.Uniform(lo.x() + half_diag, hi.x() - half_diag);
    const double y = rng.Uniform(lo.y() + half_diag, hi.y() - half_diag);
    const double yaw = rng.Uniform(0.0, std::numbers::pi);
    const Eigen::AlignedBox2d footprint(Eigen::Vector2d(x - half_diag, y - half_diag),
                                        Eigen::Vector2d(x + half_diag, y + half_diag));
    if (footprint.intersects(keep_out)) continue;
    const double corner_rcs_dbsm = rng.Uniform(6.0, 14.0);
    AddBox({x, y}, yaw, box_size, lo.z(), 3.0 * d, -6.0, 6.0, corner_rcs_dbsm, rng, &out);
    ++placed;
  }
  return scene;
}

Scene GenerateParkingLot(const ParkingLotOptions& options, const ScenePath& path_s, Random& rng) {
  assert(options.IsValid(nullptr));
  const Eigen::AlignedBox3d path = PathBounds(path_s);
  const Eigen::Vector3d lo(path.min().x() - options.margin_m, path.min().y() - options.margin_m,
                           0.0);
  const Eigen::Vector3d hi(path.max().x() + options.margin_m, path.max().y() + options.margin_m,
                           options.wall_height_m);
  Scene scene;
  scene.kind = SceneKind::kParkingLot;
  scene.bounds_s = Eigen::AlignedBox3d(lo, hi);
  const Eigen::Vector3d size = hi - lo;
  const Eigen::Vector3d ex(size.x(), 0.0, 0.0);
  const Eigen::Vector3d ey(0.0, size.y(), 0.0);
  const Eigen::Vector3d ez(0.0, 0.0, size.z());
  auto& out = scene.scatterers;
  AddSurface(lo, ex, ey, options.ground_density_per_m2, -20.0, -8.0, rng, &out);
  const double w = options.wall_density_per_m2;
  AddSurface(lo, ex, ez, w, -8.0, 6.0, rng, &out);
  AddSurface(lo + ey, ex, ez, w, -8.0, 6.0, rng, &out);
  AddSurface(lo, ey, ez, w, -8.0, 6.0, rng, &out);
  AddSurface(lo + ex, ey, ez, w, -8.0, 6.0, rng, &out);

  // Parked cars, aligned with the lot's axes like parking bays, clear of the path and of each
  // other.
  const Eigen::Vector3d car_size(1.8, 4.5, 1.5);
  const double car_half_diag = 0.5 * car_size.head<2>().norm();
  std::vector<Eigen::Vector2d> cars;
  for (int attempt = 0;
       attempt < 100 * options.parked_cars && static_cast<int>(cars.size()) < options.parked_cars;
       ++attempt) {
    const double x = rng.Uniform(lo.x() + 3.0, hi.x() - 3.0);
    const double y = rng.Uniform(lo.y() + 3.0, hi.y() - 3.0);
    const double bay_yaw = rng.Bernoulli(0.5) ? 0.0 : 0.5 * std::numbers::pi;
    const double yaw = bay_yaw + rng.Gaussian(0.05);
    const Eigen::Vector2d c(x, y);
    if (NearPath(c, path_s, options.clearance_m + car_half_diag)) continue;
    const bool overlaps = std::any_of(cars.begin(), cars.end(), [&](const Eigen::Vector2d& other) {
      return (other - c).norm() < 2.0 * car_half_diag + 0.3;
    });
    if (overlaps) continue;
    cars.push_back(c);
    const double corner_rcs_dbsm = rng.Uniform(10.0, 18.0);
    AddBox(c, yaw, car_size, 0.0, 1.5, -4.0, 8.0, corner_rcs_dbsm, rng, &out);
  }

  // Lamp poles: a column of strong returns every 0.3 m up to their height.
  int poles = 0;
  for (int attempt = 0; attempt < 100 * options.poles && poles < options.poles; ++attempt) {
    const double x = rng.Uniform(lo.x() + 1.0, hi.x() - 1.0);
    const double y = rng.Uniform(lo.y() + 1.0, hi.y() - 1.0);
    const Eigen::Vector2d c(x, y);
    if (NearPath(c, path_s, options.clearance_m + 0.2)) continue;
    const double height = rng.Uniform(4.0, 7.0);
    for (double z = 0.3; z < height; z += 0.3) {
      const double rcs_dbsm = rng.Uniform(2.0, 10.0);
      out.push_back({Eigen::Vector3d(c.x(), c.y(), z), rcs_dbsm});
    }
    ++poles;
  }
  return scene;
}

}  // namespace radcal::sim
