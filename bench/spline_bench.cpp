// Spline evaluation cost per query at random times: the inner loop of every radar and camera
// residual. The query times are drawn once, outside the timed loop, and cycled through so that
// neither the random generator nor cache-friendly sequential access flatters the numbers.
#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <random>
#include <vector>

#include "radcal/core/time.hpp"
#include "radcal/geometry/so3.hpp"
#include "radcal/spline/ceres_spline_helper.hpp"
#include "radcal/spline/so3_spline.hpp"
#include "radcal/spline/vector_spline.hpp"

namespace {

using radcal::Duration;
using radcal::Timestamp;
using radcal::spline::CeresSplineHelper;
using radcal::spline::R3Spline;
using radcal::spline::So3Kinematics;
using radcal::spline::So3Spline;

constexpr int kNumKnots = 1000;
constexpr int kNumQueries = 4096;  // a power of two, cycled with a mask
constexpr std::int64_t kDtNs = 50'000'000;
const Timestamp kT0(1'700'000'000'000'000'000);

So3Spline<4> MakeSo3Spline() {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  So3Spline<4> spline(kT0, Duration(kDtNs));
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  for (int i = 0; i < kNumKnots; ++i) {
    spline.PushBack(R);
    R = R * radcal::geometry::ExpSO3<double>(
                0.3 * Eigen::Vector3d(uniform(rng), uniform(rng), uniform(rng)));
  }
  return spline;
}

R3Spline<4> MakeR3Spline() {
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  R3Spline<4> spline(kT0, Duration(kDtNs));
  for (int i = 0; i < kNumKnots; ++i) {
    spline.PushBack(Eigen::Vector3d(uniform(rng), uniform(rng), uniform(rng)));
  }
  return spline;
}

std::vector<Timestamp> RandomTimes(Timestamp begin, Timestamp end) {
  std::mt19937 rng(3);
  std::uniform_int_distribution<std::int64_t> pick(begin.ns(), end.ns() - 1);
  std::vector<Timestamp> times(kNumQueries);
  for (Timestamp& t : times) t = Timestamp(pick(rng));
  return times;
}

// R, omega_b and alpha_b in one pass: what a radar residual needs per measurement.
void BM_So3SplineKinematics(benchmark::State& state) {
  const So3Spline<4> spline = MakeSo3Spline();
  const std::vector<Timestamp> times = RandomTimes(spline.t0(), spline.end_time());
  std::size_t i = 0;
  for (auto _ : state) {
    const So3Kinematics<double> kin = spline.Kinematics<2>(times[i++ & (kNumQueries - 1)]);
    benchmark::DoNotOptimize(kin);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_So3SplineKinematics);

// The same three quantities through three separate calls.
void BM_So3SplineSeparateCalls(benchmark::State& state) {
  const So3Spline<4> spline = MakeSo3Spline();
  const std::vector<Timestamp> times = RandomTimes(spline.t0(), spline.end_time());
  std::size_t i = 0;
  for (auto _ : state) {
    const Timestamp t = times[i++ & (kNumQueries - 1)];
    Eigen::Matrix3d R = spline.Evaluate(t);
    Eigen::Vector3d omega = spline.AngularVelocity(t);
    Eigen::Vector3d alpha = spline.AngularAcceleration(t);
    benchmark::DoNotOptimize(R);
    benchmark::DoNotOptimize(omega);
    benchmark::DoNotOptimize(alpha);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_So3SplineSeparateCalls);

// omega_b with its left-perturbation Jacobians w.r.t. the four supporting control points.
void BM_So3SplineAngularVelocityJacobian(benchmark::State& state) {
  const So3Spline<4> spline = MakeSo3Spline();
  const std::vector<Timestamp> times = RandomTimes(spline.t0(), spline.end_time());
  std::size_t i = 0;
  So3Spline<4>::Jacobian J;
  for (auto _ : state) {
    Eigen::Vector3d omega = spline.AngularVelocity(times[i++ & (kNumQueries - 1)], &J);
    benchmark::DoNotOptimize(omega);
    benchmark::DoNotOptimize(J);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_So3SplineAngularVelocityJacobian);

// Position, velocity and acceleration of the R^3 spline.
void BM_R3SplineValueAndDerivatives(benchmark::State& state) {
  const R3Spline<4> spline = MakeR3Spline();
  const std::vector<Timestamp> times = RandomTimes(spline.t0(), spline.end_time());
  std::size_t i = 0;
  for (auto _ : state) {
    const Timestamp t = times[i++ & (kNumQueries - 1)];
    Eigen::Vector3d p = spline.Value(t);
    Eigen::Vector3d v = spline.FirstDerivative(t);
    Eigen::Vector3d a = spline.SecondDerivative(t);
    benchmark::DoNotOptimize(p);
    benchmark::DoNotOptimize(v);
    benchmark::DoNotOptimize(a);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_R3SplineValueAndDerivatives);

// The Ceres path on double: quaternion blocks, a time offset, R + omega_b + alpha_b and the
// R^3 velocity, as a radar cost functor evaluates them without derivatives.
void BM_CeresHelperDouble(benchmark::State& state) {
  const So3Spline<4> rotation = MakeSo3Spline();
  const R3Spline<4> position = MakeR3Spline();
  std::vector<std::array<double, 4>> quaternions(kNumKnots);
  std::vector<std::array<double, 3>> positions(kNumKnots);
  std::vector<const double*> q_ptrs(kNumKnots);
  std::vector<const double*> p_ptrs(kNumKnots);
  for (int k = 0; k < kNumKnots; ++k) {
    Eigen::Map<Eigen::Vector4d>(quaternions[k].data()) =
        Eigen::Quaterniond(rotation.knot(k)).coeffs();
    Eigen::Map<Eigen::Vector3d>(positions[k].data()) = position.knot(k);
    q_ptrs[k] = quaternions[k].data();
    p_ptrs[k] = positions[k].data();
  }
  const CeresSplineHelper<4> helper(rotation.t0(), rotation.dt(), kNumKnots);
  const std::vector<Timestamp> times =
      RandomTimes(rotation.t0() + Duration(kDtNs), rotation.end_time() - Duration(kDtNs));
  const double tau_s = 0.0123;
  std::size_t i = 0;
  for (auto _ : state) {
    const Timestamp t = times[i++ & (kNumQueries - 1)];
    So3Kinematics<double> kin;
    Eigen::Vector3d v;
    const bool ok = helper.EvaluateSo3<2>(q_ptrs.data(), t, tau_s, &kin) &&
                    helper.EvaluateVector<1, 3>(p_ptrs.data(), t, tau_s, &v);
    benchmark::DoNotOptimize(ok);
    benchmark::DoNotOptimize(kin);
    benchmark::DoNotOptimize(v);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_CeresHelperDouble);

}  // namespace
