// Median of a sample, the robust location every stage uses for noise levels and track motion.
#pragma once

#include <algorithm>
#include <cstddef>
#include <vector>

namespace radcal {

/// The element of rank size/2 of `values` (the upper of the two middle ones for an even count,
/// so the result is always one of the samples); 0 for an empty sample. Partial selection, O(n).
inline double Median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  const auto middle = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), middle, values.end());
  return *middle;
}

}  // namespace radcal
