#include "radcal/ti_mmwave/cpu_cycle_clock.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <vector>

namespace radcal::ti_mmwave {
namespace {

constexpr double kWrapCycles = 4294967296.0;

struct Line {
  double intercept_ns;
  double slope_ns_per_cycle;
};

/// The line below all points (x increasing) that is closest to them in the sum of vertical
/// distances: the edge of the lower convex hull above the mean of x (the linear program
/// max a + b * mean(x) subject to a + b * x_i <= y_i has its optimum there). Late stamps lie above
/// the hull and have no influence; empty when x has no spread.
std::optional<Line> LowerEnvelopeLine(const std::vector<double>& x, const std::vector<double>& y) {
  std::vector<std::size_t> hull;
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
  return Line{y[a] - slope * x[a], slope};
}

}  // namespace

bool CpuCycleClockOptions::IsValid(std::string* error) const {
  if (min_samples < 3 || window < min_samples) {
    *error = "CpuCycleClock: need 3 <= min_samples <= window";
    return false;
  }
  if (!(nominal_cycles_per_second > 0) || !std::isfinite(nominal_cycles_per_second)) {
    *error = "CpuCycleClock: nominal_cycles_per_second must be positive";
    return false;
  }
  if (max_disagreement <= Duration::zero()) {
    *error = "CpuCycleClock: max_disagreement must be positive";
    return false;
  }
  return true;
}

CpuCycleClock::CpuCycleClock(CpuCycleClockOptions options) : options_(options) {
  [[maybe_unused]] std::string error;
  assert(options_.IsValid(&error));
}

Timestamp CpuCycleClock::Refine(std::uint32_t time_cpu_cycles, Timestamp host_arrival) {
  if (last_raw_cycles_ && !window_.empty()) {
    const double rate = cycles_per_second_.value_or(options_.nominal_cycles_per_second);
    const double host_elapsed_s = ToSeconds(host_arrival - window_.back().host);
    const auto delta = static_cast<std::uint32_t>(time_cpu_cycles - *last_raw_cycles_);
    // Whole wraps that the 32-bit difference cannot show, judged by the host clock.
    const double extra_wraps =
        std::round((host_elapsed_s * rate - static_cast<double>(delta)) / kWrapCycles);
    const std::int64_t step =
        static_cast<std::int64_t>(delta) +
        static_cast<std::int64_t>(std::max(0.0, extra_wraps)) * (std::int64_t{1} << 32);
    const double disagreement_s = std::abs(host_elapsed_s - static_cast<double>(step) / rate);
    if (disagreement_s > ToSeconds(options_.max_disagreement)) {
      window_.clear();
      cycles_per_second_.reset();
      ++restarts_;
    }
    unwrapped_cycles_ += step;
  }
  last_raw_cycles_ = time_cpu_cycles;
  window_.push_back(Sample{unwrapped_cycles_, host_arrival});
  if (window_.size() > options_.window) window_.pop_front();
  if (window_.size() < options_.min_samples) return host_arrival;

  // Coordinates relative to the newest sample keep the doubles exact and put it at x = 0.
  const Sample& newest = window_.back();
  std::vector<double> x(window_.size()), y(window_.size());
  for (std::size_t i = 0; i < window_.size(); ++i) {
    x[i] = static_cast<double>(window_[i].cycles - newest.cycles);
    y[i] = static_cast<double>((window_[i].host - newest.host).count());
  }
  const std::optional<Line> line = LowerEnvelopeLine(x, y);
  if (!line || !(line->slope_ns_per_cycle > 0)) return host_arrival;
  cycles_per_second_ = 1e9 / line->slope_ns_per_cycle;
  return newest.host + Duration(std::llround(line->intercept_ns));
}

}  // namespace radcal::ti_mmwave
