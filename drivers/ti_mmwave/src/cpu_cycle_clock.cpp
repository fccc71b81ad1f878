#include "radcal/ti_mmwave/cpu_cycle_clock.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <vector>

#include "radcal/platform/lower_envelope.hpp"

namespace radcal::ti_mmwave {
namespace {

constexpr double kWrapCycles = 4294967296.0;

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
  // Host time against cycles: the slope is ns per cycle, the intercept the newest frame's stamp.
  const std::optional<platform::EnvelopeLine> line = platform::LowerEnvelopeLine(x, y);
  if (!line || !(line->slope > 0)) return host_arrival;
  cycles_per_second_ = 1e9 / line->slope;
  return newest.host + Duration(std::llround(line->intercept));
}

}  // namespace radcal::ti_mmwave
