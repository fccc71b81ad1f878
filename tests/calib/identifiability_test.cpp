// AnalyzeIdentifiability on information matrices whose answer is known: the normalisation, the
// threshold, and the words that tell a technician what to do.
#include "radcal/calib/identifiability.hpp"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <string>
#include <vector>

namespace radcal::calib {
namespace {

// Information of independent parameters with the given standard deviations (rad, m, s, scale).
Eigen::MatrixXd DiagonalInformation(const Eigen::VectorXd& stddev) {
  return stddev.cwiseInverse().cwiseAbs2().asDiagonal();
}

Eigen::VectorXd WellDetermined(int n) {
  Eigen::VectorXd sd = Eigen::VectorXd::Constant(n, 0.002);  // 2 mm; 0.2 % of s = 1
  sd.head<3>().setConstant(0.001);                           // 0.06 deg
  sd[6] = 0.0005;                                            // 0.5 ms
  return sd;
}

TEST(IdentifiabilityTest, NormalisedSmallestSingularValueIsOneOverVarianceInUnits) {
  const IdentifiabilityOptions options;
  const Identifiability id =
      AnalyzeIdentifiability(DiagonalInformation(WellDetermined(8)), 1.0, options);
  ASSERT_EQ(id.parameter_names.size(), 8u);
  EXPECT_TRUE(id.identifiable);
  // The weakest is the 0.5 ms offset = 0.5 units: 1 / 0.25 = 4.
  EXPECT_NEAR(id.smallest_singular_value, 4.0, 1e-9);
  EXPECT_NEAR(id.weakest_stddev_units, 0.5, 1e-12);
  EXPECT_NEAR(std::abs(id.weakest_direction[6]), 1.0, 1e-12);
  EXPECT_EQ(id.description.rfind("all parameters identified", 0), 0u) << id.description;
}

TEST(IdentifiabilityTest, WeakLeverArmAlongCameraYAsksForRotationAboutXOrZ) {
  Eigen::VectorXd sd = WellDetermined(7);
  sd[4] = 0.5;  // t_y known to 50 cm only
  const Identifiability id =
      AnalyzeIdentifiability(DiagonalInformation(sd), 1.0, IdentifiabilityOptions{});
  EXPECT_FALSE(id.identifiable);
  EXPECT_NEAR(id.smallest_singular_value, 1.0 / (50.0 * 50.0), 1e-12);
  EXPECT_NEAR(std::abs(id.weakest_direction[4]), 1.0, 1e-12);
  EXPECT_EQ(id.description.rfind("translation along camera y is weakly excited", 0), 0u)
      << id.description;
  EXPECT_NE(id.description.find("rotate about camera x or z"), std::string::npos) << id.description;
}

TEST(IdentifiabilityTest, WeakRotationAboutCameraZAsksForTranslationAcross) {
  Eigen::VectorXd sd = WellDetermined(7);
  sd[2] = 1.0;  // rotation about z known to 57 deg only
  const Identifiability id =
      AnalyzeIdentifiability(DiagonalInformation(sd), 1.0, IdentifiabilityOptions{});
  EXPECT_FALSE(id.identifiable);
  EXPECT_NE(id.description.find("rotation about camera z"), std::string::npos) << id.description;
  EXPECT_NE(id.description.find("translate along camera x or y"), std::string::npos)
      << id.description;
}

TEST(IdentifiabilityTest, MixedDirectionIsPrintedAndUnobservableIsUnbounded) {
  Eigen::VectorXd sd = WellDetermined(7);
  Eigen::MatrixXd info = DiagonalInformation(sd);
  // t_x and t_z only seen through their difference: (1, 0, 1) / sqrt(2) is unobservable.
  info.block<3, 3>(3, 3).setZero();
  info(3, 3) = info(5, 5) = 1e4;
  info(3, 5) = info(5, 3) = -1e4;
  info(4, 4) = 1e6;
  const Identifiability id = AnalyzeIdentifiability(info, 1.0, IdentifiabilityOptions{});
  EXPECT_FALSE(id.identifiable);
  EXPECT_NEAR(id.smallest_singular_value, 0.0, 1e-9);
  EXPECT_NE(id.description.find("translation along the camera direction (0.71, 0.00, 0.71)"),
            std::string::npos)
      << id.description;
}

TEST(IdentifiabilityTest, TimeOffsetAndScaleHaveTheirOwnAdvice) {
  Eigen::VectorXd sd = WellDetermined(8);
  sd[6] = 0.1;  // 100 ms
  Identifiability id =
      AnalyzeIdentifiability(DiagonalInformation(sd), 1.0, IdentifiabilityOptions{});
  EXPECT_FALSE(id.identifiable);
  EXPECT_EQ(id.description.rfind("the time offset is weakly excited", 0), 0u) << id.description;
  sd = WellDetermined(8);
  sd[7] = 2.0 * 0.5;  // 50 % of s = 2
  id = AnalyzeIdentifiability(DiagonalInformation(sd), 2.0, IdentifiabilityOptions{});
  EXPECT_FALSE(id.identifiable);
  EXPECT_NEAR(id.weakest_stddev_units, 50.0, 1e-9);
  EXPECT_EQ(id.description.rfind("the scale is weakly excited", 0), 0u) << id.description;
}

TEST(IdentifiabilityTest, ThresholdSeparatesAndOptionsAreValidated) {
  IdentifiabilityOptions options;
  Eigen::VectorXd sd = WellDetermined(7);
  sd[6] = 0.999e-3 / std::sqrt(options.min_normalized_information);  // just inside
  EXPECT_TRUE(AnalyzeIdentifiability(DiagonalInformation(sd), 1.0, options).identifiable);
  sd[6] *= 1.002;  // just outside
  EXPECT_FALSE(AnalyzeIdentifiability(DiagonalInformation(sd), 1.0, options).identifiable);
  std::string error;
  EXPECT_TRUE(options.IsValid(&error));
  options.translation_unit_m = 0.0;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("translation_unit_m"), std::string::npos);
}

// One scale per camera segment, each normalised by 1 % of its own value: a segment whose scale is
// known to 0.5 % only is fine, one known to 40 % is named by its id.
TEST(IdentifiabilityTest, EverySegmentScaleHasItsOwnUnitAndName) {
  const std::vector<SegmentScale> scales = {{0, 1.0}, {3, 4.0}, {5, 0.25}};
  Eigen::VectorXd sd(10);
  sd.head<7>() = WellDetermined(7);
  sd[7] = 0.002;       // 0.2 % of 1
  sd[8] = 0.02;        // 0.5 % of 4: 0.5 units
  sd[9] = 0.4 * 0.25;  // 40 % of 0.25
  Identifiability id =
      AnalyzeIdentifiability(DiagonalInformation(sd), scales, IdentifiabilityOptions{});
  EXPECT_EQ(id.parameter_names,
            (std::vector<std::string>{"rot_x", "rot_y", "rot_z", "t_x", "t_y", "t_z", "tau",
                                      "scale_0", "scale_3", "scale_5"}));
  EXPECT_NEAR(id.weakest_stddev_units, 40.0, 1e-9);
  EXPECT_NEAR(std::abs(id.weakest_direction[9]), 1.0, 1e-12);
  EXPECT_FALSE(id.identifiable);
  EXPECT_EQ(id.description.rfind("the scale of camera segment 5 is weakly excited", 0), 0u)
      << id.description;
  sd[9] = 0.001;  // 0.4 %: now the 0.5 ms offset (0.5 units) and segment 3 (0.5 units) tie
  id = AnalyzeIdentifiability(DiagonalInformation(sd), scales, IdentifiabilityOptions{});
  EXPECT_TRUE(id.identifiable);
  EXPECT_NEAR(id.smallest_singular_value, 4.0, 1e-9);
  // A single scale keeps the historical name, and the (information, scale) form agrees.
  const Identifiability one =
      AnalyzeIdentifiability(DiagonalInformation(WellDetermined(8)), {{7, 2.0}}, {});
  const Identifiability legacy =
      AnalyzeIdentifiability(DiagonalInformation(WellDetermined(8)), 2.0, {});
  EXPECT_EQ(one.parameter_names.back(), "scale");
  EXPECT_EQ(one.smallest_singular_value, legacy.smallest_singular_value);
  EXPECT_EQ(ScaleParameterNames({}).size(), 0u);
}

}  // namespace
}  // namespace radcal::calib
