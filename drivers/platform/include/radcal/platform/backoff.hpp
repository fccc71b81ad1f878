// The reconnect back-off of every driver that reopens a lost device (the serial port, the camera,
// the CAN transport): the wait starts at `initial`, grows by `factor` after each failed attempt up
// to `max`, and starts again at `initial` once the device is back.
#pragma once

#include <cmath>
#include <string>

#include "radcal/core/time.hpp"

namespace radcal::platform {

/// Reports each problem of the settings `initial_backoff`, `max_backoff`, `backoff_factor` (the
/// option names every driver uses) to `report(const std::string&)`.
template <typename Report>
void CheckBackoff(Duration initial, Duration max, double factor, Report&& report) {
  if (initial <= Duration::zero()) report(std::string("initial_backoff must be > 0"));
  if (max < initial) report(std::string("max_backoff must be >= initial_backoff"));
  if (!std::isfinite(factor) || factor < 1.0) report(std::string("backoff_factor must be >= 1"));
}

/// The wait after one more failed attempt: `current` times `factor`, at most `max`.
inline Duration GrowBackoff(Duration current, Duration max, double factor) {
  const double grown = static_cast<double>(current.count()) * factor;
  return grown >= static_cast<double>(max.count()) ? max
                                                   : Duration(static_cast<Duration::rep>(grown));
}

}  // namespace radcal::platform
