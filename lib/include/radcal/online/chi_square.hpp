// The chi-square distribution's CDF and quantile, for the significance of a squared Mahalanobis
// distance (drift_detector.hpp): d^T P^-1 d of a k-dimensional Gaussian d ~ N(0, P) is chi-square
// with k degrees of freedom.
//
// CDF(x; k) = P(k / 2, x / 2), the regularised lower incomplete gamma function, evaluated by its
// power series below a + 1 and by the continued fraction of its complement above (Numerical
// Recipes, section 6.2), to about 1e-14 relative. The quantile is the root of CDF(x; k) = p by
// bisection on a bracket that is doubled until it holds the root.
#pragma once

namespace radcal::online {

/// P(X <= x) for X ~ chi-square(dof); dof >= 1 (asserted), x <= 0 gives 0.
double ChiSquareCdf(double x, int dof);

/// The x with ChiSquareCdf(x, dof) = p; p in (0, 1) and dof >= 1 (asserted).
double ChiSquareQuantile(double p, int dof);

}  // namespace radcal::online
