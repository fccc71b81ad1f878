// Scene: the static radar scatterers that the rig moves through, in the scene frame s.
//
// The scene frame is static and gravity aligned (z up, floor/ground at z = 0); every radar return
// from a scatterer here is a static inlier whose Doppler obeys doppler = -u . v_r. Two kinds of
// scene match the trajectory profiles:
//   room         (handheld, agile) an axis-aligned room around the path, at least `clearance_m`
//   from
//                it: walls, floor and ceiling as weak diffuse surfaces, plus furniture-sized boxes
//                (tables, shelves, cabinets) with stronger returns and a few corner-like
//                reflectors;
//   parking lot  (vehicle) sparse weak ground returns, car-sized clusters parked beside the path,
//                lamp poles, and building walls around the lot.
// Scatterers are points with a radar cross-section; occlusion and specular effects are not modelled
// (the radar sees every scatterer in its field of view, thinned by the detection probability and
// the SNR gate of RadarSimulatorOptions). The scene is built around a sample of the radar
// positions, so the radar stays inside the room and off the parked cars whatever the random
// trajectory is.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <functional>
#include <string>
#include <vector>

#include "radcal/sim/random.hpp"

namespace radcal::sim {

struct Scatterer {
  Eigen::Vector3d p_s_m = Eigen::Vector3d::Zero();
  /// Radar cross-section [dBsm]; sets the SNR of the return.
  double rcs_dbsm = 0.0;
};

enum class SceneKind { kRoom, kParkingLot };

struct Scene {
  SceneKind kind = SceneKind::kRoom;
  std::vector<Scatterer> scatterers;
  /// Axis-aligned bounds of the room or lot (walls included) in the scene frame [m].
  Eigen::AlignedBox3d bounds_s;
};

struct RoomOptions {
  /// Least horizontal distance from the path to a wall, and vertical to the ceiling/floor [m].
  double clearance_m = 1.5;
  /// Each wall is pushed out by a further random distance in [0, max] [m].
  double max_extra_size_m = 2.5;
  /// Ceiling height range [m]; raised if the path needs more.
  double min_height_m = 2.6;
  double max_height_m = 3.2;
  /// Scatterers per square metre of wall, floor and ceiling.
  double surface_density_per_m2 = 2.0;
  /// Number of furniture boxes, uniform in [min, max].
  int min_clutter_objects = 5;
  int max_clutter_objects = 10;

  bool IsValid(std::string* error) const;
};

struct ParkingLotOptions {
  /// Distance from the path to the surrounding building walls [m].
  double margin_m = 15.0;
  /// Least distance from the path to a parked car's or pole's surface [m].
  double clearance_m = 3.0;
  int parked_cars = 30;
  int poles = 14;
  /// Ground scatterers per square metre (grazing-angle returns are rare).
  double ground_density_per_m2 = 0.08;
  /// Building wall scatterers per square metre.
  double wall_density_per_m2 = 0.3;
  double wall_height_m = 8.0;

  bool IsValid(std::string* error) const;
};

/// Called with each position of a path in turn; returning false ends the visit early.
using PathVisitor = std::function<bool(const Eigen::Vector3d& p_s)>;

/// The positions the radar passes through (scene frame), visited in order, as often as the scene
/// needs. A path may be a stored list or a trajectory sampled anew on every visit, so that the
/// scene of an hour of motion needs no memory for its path.
using ScenePath = std::function<void(const PathVisitor& visit)>;

/// A path of stored positions; `path_s` must outlive the returned function.
ScenePath StoredPath(const std::vector<Eigen::Vector3d>& path_s);

/// A room around `path` (it must have at least one position).
Scene GenerateRoom(const RoomOptions& options, const ScenePath& path, Random& rng);

/// A parking lot around `path`, with cars and poles kept clear of it.
Scene GenerateParkingLot(const ParkingLotOptions& options, const ScenePath& path, Random& rng);

}  // namespace radcal::sim
