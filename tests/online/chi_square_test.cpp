// The chi-square CDF and quantile against tabulated values.
#include "radcal/online/chi_square.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace radcal::online {
namespace {

struct Tabulated {
  double p;
  int dof;
  double quantile;
};

// NIST/SEMATECH e-Handbook, table 1.3.6.7.4 (upper critical values), 3 decimals.
constexpr Tabulated kTable[] = {
    {0.95, 1, 3.841},   {0.99, 1, 6.635},   {0.999, 1, 10.828}, {0.999, 2, 13.816},
    {0.999, 3, 16.266}, {0.999, 4, 18.467}, {0.999, 5, 20.515}, {0.999, 6, 22.458},
    {0.999, 7, 24.322}, {0.95, 7, 14.067},  {0.90, 3, 6.251},   {0.10, 5, 1.610},
};

TEST(ChiSquareTest, QuantilesMatchTheTable) {
  for (const Tabulated& row : kTable) {
    EXPECT_NEAR(ChiSquareQuantile(row.p, row.dof), row.quantile, 6e-4)
        << "p " << row.p << " dof " << row.dof;
  }
}

TEST(ChiSquareTest, CdfInvertsTheQuantileAndHasClosedFormsForOneAndTwo) {
  for (int dof = 1; dof <= 10; ++dof) {
    for (double p : {1e-4, 0.05, 0.5, 0.9, 0.999, 1.0 - 1e-7}) {
      EXPECT_NEAR(ChiSquareCdf(ChiSquareQuantile(p, dof), dof), p, 1e-10) << dof << " " << p;
    }
  }
  for (double x : {0.01, 0.5, 2.0, 7.0, 30.0}) {
    EXPECT_NEAR(ChiSquareCdf(x, 1), std::erf(std::sqrt(x / 2.0)), 1e-13) << x;
    EXPECT_NEAR(ChiSquareCdf(x, 2), 1.0 - std::exp(-x / 2.0), 1e-13) << x;
  }
  EXPECT_EQ(ChiSquareCdf(0.0, 3), 0.0);
  EXPECT_EQ(ChiSquareCdf(-1.0, 3), 0.0);
}

}  // namespace
}  // namespace radcal::online
