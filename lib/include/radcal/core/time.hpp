// Time in radcal.
//
// Inside the library every instant is an integer count of nanoseconds on one sensor clock, carried
// by the strong type Timestamp so that it cannot be confused with a duration, a frame number or
// seconds. Seconds as double appear only at text boundaries (CLI, JSON, CSV, TUM); the conversions
// below are the only place where that rounding happens. int64 nanoseconds cover +-292 years, and
// unlike double seconds they keep 1 ns resolution for Unix-epoch stamps, where a double already
// loses ~0.2 us.
//
// Durations are std::chrono::nanoseconds: already a strong int64 type, with literals (20ms) and
// arithmetic that the standard library gets right.
#pragma once

#include <chrono>
#include <cmath>
#include <compare>
#include <cstdint>

namespace radcal {

using Duration = std::chrono::nanoseconds;

class Timestamp {
 public:
  constexpr Timestamp() = default;
  constexpr explicit Timestamp(std::int64_t ns) : ns_(ns) {}

  /// Rounds to the nearest nanosecond. The caller checks std::isfinite first.
  static Timestamp FromSeconds(double seconds) { return Timestamp(std::llround(seconds * 1e9)); }

  constexpr std::int64_t ns() const { return ns_; }
  constexpr double seconds() const { return static_cast<double>(ns_) * 1e-9; }

  constexpr auto operator<=>(const Timestamp&) const = default;

  constexpr Timestamp& operator+=(Duration d) {
    ns_ += d.count();
    return *this;
  }
  constexpr Timestamp& operator-=(Duration d) {
    ns_ -= d.count();
    return *this;
  }
  friend constexpr Timestamp operator+(Timestamp t, Duration d) { return t += d; }
  friend constexpr Timestamp operator-(Timestamp t, Duration d) { return t -= d; }
  friend constexpr Duration operator-(Timestamp a, Timestamp b) { return Duration(a.ns_ - b.ns_); }

 private:
  std::int64_t ns_ = 0;
};

/// Seconds of a duration as double, for text output and for the continuous-time math that needs it.
constexpr double ToSeconds(Duration d) {
  return static_cast<double>(d.count()) * 1e-9;
}

/// A duration from seconds, rounded to the nearest nanosecond.
inline Duration DurationFromSeconds(double seconds) {
  return Duration(std::llround(seconds * 1e9));
}

}  // namespace radcal
