// Shared inputs of the sliding-window, spline and monitor tests: simulated scenarios (generated
// once per test binary) and the merge of their two streams into a window in stamp order.
#pragma once

#include <cstdint>
#include <map>
#include <tuple>
#include <utility>
#include <vector>

#include "radcal/online/sliding_window.hpp"
#include "radcal/sim/scenario.hpp"

namespace radcal::online::testing {

/// A 60 s scenario of `profile` with camera poses of unknown scale, 1 mrad / 2 mm of pose noise
/// (vehicle: metric, 1 mrad / 1 mm, as calib's motion tests); generated once per binary.
inline const sim::Scenario& CachedScenario(sim::TrajectoryProfile profile, std::uint64_t seed,
                                           double duration_s = 60.0) {
  static std::map<std::tuple<int, std::uint64_t, double>, sim::Scenario> cache;
  const auto key = std::make_tuple(static_cast<int>(profile), seed, duration_s);
  auto it = cache.find(key);
  if (it == cache.end()) {
    sim::ScenarioOptions options = sim::ScenarioOptions::ForProfile(profile, seed);
    options.duration_s = duration_s;
    options.camera.rotation_sigma_rad = 1e-3;
    if (profile == sim::TrajectoryProfile::kVehicle) {
      options.metric = true;
      options.camera.translation_sigma_m = 1e-3;
    } else {
      options.metric = false;
      options.camera.translation_sigma_m = 2e-3;
    }
    it = cache.emplace(key, sim::GenerateScenario(options)).first;
  }
  return it->second;
}

/// Feeds radar frames and camera poses in stamp order (radar first on a tie).
inline void Feed(const std::vector<RadarFrame>& frames, const std::vector<StampedPose>& poses,
                 SlidingWindow* window) {
  std::size_t i = 0;
  std::size_t j = 0;
  while (i < frames.size() || j < poses.size()) {
    if (j == poses.size() || (i < frames.size() && frames[i].stamp <= poses[j].stamp)) {
      (void)window->AddRadarFrame(frames[i++]);
    } else {
      (void)window->AddCameraPose(poses[j++]);
    }
  }
}

}  // namespace radcal::online::testing
