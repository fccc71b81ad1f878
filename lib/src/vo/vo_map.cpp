#include "radcal/vo/vo_map.hpp"

#include <cassert>
#include <unordered_set>

namespace radcal::vo {

void VoMap::PopOldestKeyframe() {
  assert(!keyframes.empty());
  keyframes.pop_front();
  std::unordered_set<TrackId> observed;
  for (const Keyframe& keyframe : keyframes) {
    for (const auto& [id, x] : keyframe.observations) observed.insert(id);
  }
  std::erase_if(points, [&](const auto& entry) { return !observed.contains(entry.first); });
}

}  // namespace radcal::vo
