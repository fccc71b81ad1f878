#include "radcal/spline/ceres_spline_helper.hpp"

#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <limits>
#include <type_traits>
#include <vector>

#include "radcal/geometry/quaternion.hpp"
#include "radcal/geometry/so3.hpp"
#include "spline_test_support.hpp"

namespace radcal::spline {
namespace {

using testing::kDtNs;
using testing::QueryTimes;
using testing::RandomSo3Spline;
using testing::RandomVectorSpline;
using testing::RelNear;

// Both sides are exact derivatives evaluated in floating point along different operation orders
// (quaternion logarithms here, rotation matrices in the runtime spline); they agree to a few
// hundred ulps of the quantities' scale.
constexpr double kPathTol = 1e-11;

// Parameter blocks as a cost functor receives them: quaternions [x y z w] and 3-vectors.
struct Blocks {
  std::vector<std::array<double, 4>> quaternions;
  std::vector<std::array<double, 3>> positions;
  std::vector<const double*> quaternion_ptrs;
  std::vector<const double*> position_ptrs;
};

template <int K>
Blocks MakeBlocks(const So3Spline<K>& rotation, const VectorSpline<3, K>& position) {
  Blocks b;
  for (const Eigen::Matrix3d& R : rotation.knots()) {
    std::array<double, 4> q;
    Eigen::Map<Eigen::Vector4d>(q.data()) = Eigen::Quaterniond(R).coeffs();
    b.quaternions.push_back(q);
  }
  for (const Eigen::Vector3d& p : position.knots()) b.positions.push_back({p.x(), p.y(), p.z()});
  for (const auto& q : b.quaternions) b.quaternion_ptrs.push_back(q.data());
  for (const auto& p : b.positions) b.position_ptrs.push_back(p.data());
  return b;
}

template <typename OrderT>
class CeresSplineHelperTest : public ::testing::Test {};
TYPED_TEST_SUITE(CeresSplineHelperTest, testing::Orders);

// On double, the helper reproduces the runtime splines on a dense grid (every 1 ms).
TYPED_TEST(CeresSplineHelperTest, DoublePathEqualsRuntimeSplinesOnDenseGrid) {
  constexpr int K = TypeParam::value;
  const auto rotation = RandomSo3Spline<K>(14, 1);
  const auto position = RandomVectorSpline<3, K>(14, 2);
  const Blocks b = MakeBlocks<K>(rotation, position);
  const CeresSplineHelper<K> helper(rotation.t0(), rotation.dt(),
                                    static_cast<int>(rotation.num_knots()));
  int count = 0;
  for (Timestamp t = rotation.t0(); t < rotation.end_time(); t += Duration(1'000'000)) {
    So3Kinematics<double> kin;
    ASSERT_TRUE(helper.template EvaluateSo3<2>(b.quaternion_ptrs.data(), t, 0.0, &kin));
    const So3Kinematics<double> expected = rotation.template Kinematics<2>(t);
    EXPECT_TRUE(RelNear(kin.R_wb, expected.R_wb, kPathTol));
    EXPECT_TRUE(RelNear(kin.omega_b, expected.omega_b, kPathTol));
    EXPECT_TRUE(RelNear(kin.alpha_b, expected.alpha_b, kPathTol));
    Eigen::Vector3d p, v, a;
    ASSERT_TRUE((helper.template EvaluateVector<0, 3>(b.position_ptrs.data(), t, 0.0, &p)));
    ASSERT_TRUE((helper.template EvaluateVector<1, 3>(b.position_ptrs.data(), t, 0.0, &v)));
    ASSERT_TRUE((helper.template EvaluateVector<2, 3>(b.position_ptrs.data(), t, 0.0, &a)));
    EXPECT_TRUE(RelNear(p, position.Value(t), kPathTol));
    EXPECT_TRUE(RelNear(v, position.FirstDerivative(t), kPathTol));
    EXPECT_TRUE(RelNear(a, position.SecondDerivative(t), kPathTol));
    ++count;
  }
  EXPECT_EQ(count, static_cast<int>(rotation.num_segments()) * 100);
}

// Under autodiff, the Jet derivative parts equal the runtime spline's analytic Jacobians: the
// supporting quaternions are q_j(psi_j) = Exp(psi_j) q_j (the left perturbation, as
// EigenQuaternionManifold applies it) with psi_j the Jet variables 3j..3j+2, and tau is variable
// 3K.
TYPED_TEST(CeresSplineHelperTest, JetDerivativesEqualAnalyticJacobians) {
  constexpr int K = TypeParam::value;
  using Jet = ceres::Jet<double, 3 * K + 1>;
  using JetVector3 = geometry::Vector3<Jet>;
  const auto rotation = RandomSo3Spline<K>(12, 3);
  const auto position = RandomVectorSpline<3, K>(12, 4);
  const Blocks b = MakeBlocks<K>(rotation, position);
  const int n = static_cast<int>(rotation.num_knots());
  const CeresSplineHelper<K> helper(rotation.t0(), rotation.dt(), n);
  const Jet tau(0.0, 3 * K);

  for (Timestamp t : QueryTimes(rotation.t0(), rotation.end_time(), 40, 5)) {
    const std::size_t s = rotation.grid().Locate(t).index;
    std::vector<std::array<Jet, 4>> q_jet(n);
    std::vector<std::array<Jet, 3>> p_jet(n);
    std::vector<const Jet*> q_ptrs(n);
    std::vector<const Jet*> p_ptrs(n);
    for (int i = 0; i < n; ++i) {
      const Eigen::Map<const Eigen::Quaterniond> q(b.quaternions[i].data());
      Eigen::Quaternion<Jet> q_i = q.cast<Jet>();
      JetVector3 p_i = position.knot(i).template cast<Jet>();
      const int j = i - static_cast<int>(s);
      if (j >= 0 && j < K) {
        JetVector3 psi;
        for (int c = 0; c < 3; ++c) {
          psi(c) = Jet(0.0, 3 * j + c);
          p_i(c).v[3 * j + c] = 1.0;
        }
        q_i = geometry::ExpQuaternion<Jet>(psi) * q_i;
      }
      for (int c = 0; c < 4; ++c) q_jet[i][c] = q_i.coeffs()(c);
      for (int c = 0; c < 3; ++c) p_jet[i][c] = p_i(c);
      q_ptrs[i] = q_jet[i].data();
      p_ptrs[i] = p_jet[i].data();
    }

    So3Kinematics<Jet> kin;
    ASSERT_TRUE(helper.template EvaluateSo3<2>(q_ptrs.data(), t, tau, &kin));
    typename So3Spline<K>::Jacobian J_R, J_omega, J_alpha;
    Eigen::Vector3d dR_dtau, domega_dtau, dalpha_dtau;
    const Eigen::Matrix3d R = rotation.Evaluate(t, &J_R, &dR_dtau);
    rotation.AngularVelocity(t, &J_omega, &domega_dtau);
    rotation.AngularAcceleration(t, &J_alpha, &dalpha_dtau);

    // The rotation's derivative is read through delta = Log(R(psi, tau) R^T), the left form.
    const JetVector3 delta =
        geometry::LogSO3<Jet>(geometry::Matrix3<Jet>(kin.R_wb * R.transpose().cast<Jet>()));
    auto jacobian = [](const JetVector3& f, int first_var) {
      Eigen::Matrix3d m;
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) m(r, c) = f(r).v[first_var + c];
      }
      return m;
    };
    auto tau_part = [](const JetVector3& f) {
      return Eigen::Vector3d(f(0).v[3 * K], f(1).v[3 * K], f(2).v[3 * K]);
    };
    for (int j = 0; j < K; ++j) {
      EXPECT_TRUE(RelNear(J_R.d_d_knot[j], jacobian(delta, 3 * j), kPathTol)) << "R, knot " << j;
      EXPECT_TRUE(RelNear(J_omega.d_d_knot[j], jacobian(kin.omega_b, 3 * j), kPathTol))
          << "omega, knot " << j;
      EXPECT_TRUE(RelNear(J_alpha.d_d_knot[j], jacobian(kin.alpha_b, 3 * j), kPathTol))
          << "alpha, knot " << j;
    }
    EXPECT_TRUE(RelNear(dR_dtau, tau_part(delta), kPathTol));
    EXPECT_TRUE(RelNear(domega_dtau, tau_part(kin.omega_b), kPathTol));
    EXPECT_TRUE(RelNear(dalpha_dtau, tau_part(kin.alpha_b), kPathTol));

    auto check_vector = [&](auto derivative_tag) {
      constexpr int D = decltype(derivative_tag)::value;
      JetVector3 value;
      ASSERT_TRUE((helper.template EvaluateVector<D, 3>(p_ptrs.data(), t, tau, &value)));
      typename VectorSpline<3, K>::Jacobian J;
      Eigen::Vector3d d_dtau;
      position.template Evaluate<D>(t, &J, &d_dtau);
      for (int j = 0; j < K; ++j) {
        EXPECT_TRUE(RelNear(Eigen::Matrix3d(J.weight[j] * Eigen::Matrix3d::Identity()),
                            jacobian(value, 3 * j), kPathTol))
            << "position derivative " << D << ", knot " << j;
      }
      EXPECT_TRUE(RelNear(d_dtau, tau_part(value), kPathTol)) << "position derivative " << D;
    };
    check_vector(std::integral_constant<int, 0>{});
    check_vector(std::integral_constant<int, 1>{});
    check_vector(std::integral_constant<int, 2>{});
  }
}

// A time shift that moves the evaluation into the next (or previous) segment picks that segment:
// the helper at (t, tau) equals the runtime spline at t + tau, on a span that starts at knot 2.
TYPED_TEST(CeresSplineHelperTest, TimeShiftCrossesSegmentsWithinTheSpan) {
  constexpr int K = TypeParam::value;
  const auto rotation = RandomSo3Spline<K>(14, 6);
  const auto position = RandomVectorSpline<3, K>(14, 7);
  const Blocks b = MakeBlocks<K>(rotation, position);
  constexpr int kFirst = 2;
  constexpr int kSpan = K + 3;  // four segments
  const CeresSplineHelper<K> helper(rotation.grid().KnotTime(kFirst), rotation.dt(), kSpan);
  const double* const* q = b.quaternion_ptrs.data() + kFirst;
  const double* const* p = b.position_ptrs.data() + kFirst;
  const Timestamp t = rotation.grid().KnotTime(kFirst + 2) - Duration(1'000'000);  // 1 ms early
  for (std::int64_t shift_ns : {2'500'000LL, -95'000'000LL, 150'000'000LL, -150'000'000LL}) {
    const double tau_s = static_cast<double>(shift_ns) * 1e-9;
    const Timestamp shifted(t.ns() + shift_ns);
    So3Kinematics<double> kin;
    ASSERT_TRUE(helper.template EvaluateSo3<2>(q, t, tau_s, &kin)) << shift_ns;
    const So3Kinematics<double> expected = rotation.template Kinematics<2>(shifted);
    EXPECT_TRUE(RelNear(kin.R_wb, expected.R_wb, kPathTol)) << shift_ns;
    EXPECT_TRUE(RelNear(kin.omega_b, expected.omega_b, kPathTol)) << shift_ns;
    EXPECT_TRUE(RelNear(kin.alpha_b, expected.alpha_b, kPathTol)) << shift_ns;
    Eigen::Vector3d v;
    ASSERT_TRUE((helper.template EvaluateVector<1, 3>(p, t, tau_s, &v)));
    EXPECT_TRUE(RelNear(v, position.FirstDerivative(shifted), kPathTol)) << shift_ns;
  }
}

TYPED_TEST(CeresSplineHelperTest, RejectsTimesOutsideTheSpan) {
  constexpr int K = TypeParam::value;
  const auto rotation = RandomSo3Spline<K>(K + 2, 8);
  const auto position = RandomVectorSpline<3, K>(K + 2, 9);
  const Blocks b = MakeBlocks<K>(rotation, position);
  const CeresSplineHelper<K> helper(rotation.t0(), rotation.dt(),
                                    static_cast<int>(rotation.num_knots()));
  const Timestamp start = rotation.t0();
  const Timestamp last = rotation.end_time() - Duration(1);
  So3Kinematics<double> kin;
  Eigen::Vector3d v;
  EXPECT_TRUE(helper.template EvaluateSo3<1>(b.quaternion_ptrs.data(), start, 0.0, &kin));
  EXPECT_TRUE(helper.template EvaluateSo3<1>(b.quaternion_ptrs.data(), last, 0.0, &kin));
  EXPECT_FALSE(helper.template EvaluateSo3<1>(b.quaternion_ptrs.data(), start, -1e-6, &kin));
  EXPECT_FALSE(helper.template EvaluateSo3<1>(b.quaternion_ptrs.data(), last, 2e-9, &kin));
  EXPECT_FALSE((helper.template EvaluateVector<0, 3>(b.position_ptrs.data(), start, -1e-6, &v)));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(helper.template EvaluateSo3<1>(b.quaternion_ptrs.data(), start, nan, &kin));
  EXPECT_FALSE((helper.template EvaluateVector<0, 3>(b.position_ptrs.data(), start, nan, &v)));
  // A time offset as a Jet behaves the same way: only its scalar part picks the segment.
  using Jet = ceres::Jet<double, 1>;
  std::vector<std::array<Jet, 4>> q_jet;
  std::vector<const Jet*> ptrs;
  for (const auto& q : b.quaternions) q_jet.push_back({Jet(q[0]), Jet(q[1]), Jet(q[2]), Jet(q[3])});
  for (const auto& q : q_jet) ptrs.push_back(q.data());
  So3Kinematics<Jet> kin_jet;
  EXPECT_TRUE(helper.template EvaluateSo3<1>(ptrs.data(), start, Jet(1e-6, 0), &kin_jet));
  EXPECT_FALSE(helper.template EvaluateSo3<1>(ptrs.data(), start, Jet(-1e-6, 0), &kin_jet));
}

}  // namespace
}  // namespace radcal::spline
