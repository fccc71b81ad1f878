#include "radcal/platform/lower_envelope.hpp"

#include <cassert>
#include <cstddef>
#include <vector>

namespace radcal::platform {

std::optional<EnvelopeLine> LowerEnvelopeLine(std::span<const double> x,
                                              std::span<const double> y) {
  assert(x.size() == y.size());
  std::vector<std::size_t> hull;
  hull.reserve(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    while (hull.size() >= 2) {
      const std::size_t a = hull[hull.size() - 2], b = hull.back();
      // Drop b when it lies on or above the segment a-i (not a lower-hull vertex).
      const double cross = (x[b] - x[a]) * (y[i] - y[a]) - (y[b] - y[a]) * (x[i] - x[a]);
      if (cross > 0) break;
      hull.pop_back();
    }
    hull.push_back(i);
  }
  if (hull.size() < 2) return std::nullopt;
  double mean_x = 0;
  for (const double value : x) mean_x += value;
  mean_x /= static_cast<double>(x.size());
  std::size_t edge = 0;
  while (edge + 2 < hull.size() && x[hull[edge + 1]] < mean_x) ++edge;
  const std::size_t a = hull[edge], b = hull[edge + 1];
  if (!(x[b] > x[a])) return std::nullopt;
  const double slope = (y[b] - y[a]) / (x[b] - x[a]);
  return EnvelopeLine{y[a] - slope * x[a], slope};
}

}  // namespace radcal::platform
