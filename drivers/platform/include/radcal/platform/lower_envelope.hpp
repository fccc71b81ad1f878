// LowerEnvelopeLine: the straight line under a cloud of (x, y) points that hugs it from below.
//
// Two clocks related by arrival are related by a line plus a delay that is never negative:
//   y_i = a + b * x_i + latency_i,   latency_i >= 0,
// where x is the sensor's own time (a cycle counter, a message stamp) and y the host's arrival
// time, or the difference of the two. Least squares would be pulled up and tilted by the late
// samples; the one-way-delay estimate of Moon, Skelly and Towsley (1999) is the line below every
// point that minimises the sum of vertical distances, a linear program whose optimum is the edge of
// the lower convex hull above the mean of x, found in O(n). Late samples lie above the hull and
// cannot move it; its error shrinks like 1/n instead of 1/sqrt(n).
#pragma once

#include <optional>
#include <span>

namespace radcal::platform {

struct EnvelopeLine {
  double intercept = 0.0;
  double slope = 0.0;

  double At(double x) const { return intercept + slope * x; }
};

/// The lower-envelope line of the points (x[i], y[i]), x strictly increasing (asserted: same
/// sizes). Empty when fewer than two points or no spread in x. Callers keep the values small
/// (relative to a recent sample) so that doubles stay exact.
std::optional<EnvelopeLine> LowerEnvelopeLine(std::span<const double> x, std::span<const double> y);

}  // namespace radcal::platform
