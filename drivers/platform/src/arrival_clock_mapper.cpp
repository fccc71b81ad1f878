#include "radcal/platform/arrival_clock_mapper.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <vector>

#include "radcal/platform/lower_envelope.hpp"

namespace radcal::platform {

bool ArrivalClockMapperOptions::IsValid(std::string* error) const {
  std::string reasons;
  const auto fail = [&reasons](const std::string& why) {
    if (!reasons.empty()) reasons += "; ";
    reasons += why;
  };
  if (bin_width <= Duration::zero()) fail("bin_width must be > 0");
  if (horizon < bin_width) fail("horizon must be >= bin_width");
  if (min_bins < 2) fail("min_bins must be >= 2");
  if (max_disagreement <= Duration::zero()) fail("max_disagreement must be > 0");
  if (late_samples_to_restart < 1) fail("late_samples_to_restart must be >= 1");
  if (error != nullptr) *error = reasons;
  return reasons.empty();
}

ArrivalClockMapper::ArrivalClockMapper(ArrivalClockMapperOptions options) : options_(options) {
  [[maybe_unused]] std::string error;
  assert(options_.IsValid(&error));
}

void ArrivalClockMapper::Restart() {
  bins_.clear();
  consecutive_late_ = 0;
  ++restarts_;
}

std::int64_t ArrivalClockMapper::OffsetAt(Timestamp stamp) const {
  assert(!bins_.empty());
  std::int64_t lowest = bins_.front().offset_ns;
  for (const Bin& bin : bins_) lowest = std::min(lowest, bin.offset_ns);
  if (bins_.size() < options_.min_bins) return lowest;
  // Coordinates relative to the query and to the lowest offset keep the doubles exact, however
  // large the clocks' offset.
  std::vector<double> x(bins_.size()), y(bins_.size());
  for (std::size_t i = 0; i < bins_.size(); ++i) {
    x[i] = static_cast<double>((bins_[i].stamp - stamp).count());
    y[i] = static_cast<double>(bins_[i].offset_ns - lowest);
  }
  const std::optional<EnvelopeLine> line = LowerEnvelopeLine(x, y);
  if (!line) return lowest;
  return lowest + std::llround(line->At(0.0));
}

Timestamp ArrivalClockMapper::Map(Timestamp source_stamp, Timestamp arrival) {
  const std::int64_t offset_ns = arrival.ns() - source_stamp.ns();
  if (!bins_.empty()) {
    if (source_stamp <= last_stamp_) {
      Restart();
    } else {
      const std::int64_t disagreement_ns = offset_ns - OffsetAt(source_stamp);
      const std::int64_t max_ns = options_.max_disagreement.count();
      if (disagreement_ns < -max_ns) {
        Restart();  // the source's clock jumped ahead
      } else if (disagreement_ns > max_ns) {
        ++late_samples_;
        if (++consecutive_late_ >= options_.late_samples_to_restart) Restart();
      } else {
        consecutive_late_ = 0;
      }
    }
  }
  if (bins_.empty()) origin_ = source_stamp;
  last_stamp_ = source_stamp;

  const std::int64_t index = (source_stamp - origin_).count() / options_.bin_width.count();
  if (!bins_.empty() && bins_.back().index == index) {
    Bin& bin = bins_.back();
    if (offset_ns < bin.offset_ns) {
      bin.stamp = source_stamp;
      bin.offset_ns = offset_ns;
    }
  } else {
    bins_.push_back(Bin{index, source_stamp, offset_ns});
  }
  while (bins_.front().stamp < source_stamp - options_.horizon) bins_.pop_front();

  const Timestamp mapped(source_stamp.ns() + OffsetAt(source_stamp));
  return std::min(mapped, arrival);
}

}  // namespace radcal::platform
