#include "radcal/radar/ego_velocity_options.hpp"

#include <gtest/gtest.h>

#include <functional>
#include <string>
#include <vector>

#include "radcal/radar/ego_velocity_status.hpp"

namespace radcal::radar {
namespace {

TEST(EgoVelocityOptionsTest, DefaultsAreValidAndDescribed) {
  const EgoVelocityOptions options;
  std::string error;
  EXPECT_TRUE(options.IsValid(&error)) << error;
  const std::string text = options.Describe();
  for (const char* name : {"min_range_m = 0.3", "min_inliers = 15", "min_inlier_ratio = 0.5",
                           "model = auto", "fit = least_squares", "doppler_ambiguity_mps = 0"}) {
    EXPECT_NE(text.find(name), std::string::npos) << name;
  }
}

TEST(EgoVelocityOptionsTest, EveryInvalidFieldIsNamed) {
  struct Case {
    const char* field;
    std::function<void(EgoVelocityOptions&)> spoil;
  };
  const std::vector<Case> cases = {
      {"range", [](EgoVelocityOptions& o) { o.max_range_m = o.min_range_m; }},
      {"azimuth", [](EgoVelocityOptions& o) { o.min_azimuth_rad = 1.0, o.max_azimuth_rad = 0.5; }},
      {"elevation", [](EgoVelocityOptions& o) { o.max_elevation_rad = 2.0; }},
      {"min_snr_db", [](EgoVelocityOptions& o) { o.min_snr_db = std::nan(""); }},
      {"doppler_sigma_mps", [](EgoVelocityOptions& o) { o.doppler_sigma_mps = 0.0; }},
      {"angle sigmas", [](EgoVelocityOptions& o) { o.azimuth_sigma_rad = -0.1; }},
      {"inlier_threshold_sigmas", [](EgoVelocityOptions& o) { o.inlier_threshold_sigmas = 0.0; }},
      {"zero_velocity_threshold_mps",
       [](EgoVelocityOptions& o) { o.zero_velocity_threshold_mps = -1.0; }},
      {"zero_velocity_min_sigma_mps",
       [](EgoVelocityOptions& o) { o.zero_velocity_min_sigma_mps = 0.0; }},
      {"ransac_success_probability",
       [](EgoVelocityOptions& o) { o.ransac_success_probability = 1.0; }},
      {"RANSAC iterations", [](EgoVelocityOptions& o) { o.ransac_max_iterations = 5; }},
      {"refinement_iterations", [](EgoVelocityOptions& o) { o.refinement_iterations = 0; }},
      {"odr_max_iterations", [](EgoVelocityOptions& o) { o.odr_max_iterations = 0; }},
      {"min_inliers", [](EgoVelocityOptions& o) { o.min_inliers = 3; }},
      {"min_inlier_ratio", [](EgoVelocityOptions& o) { o.min_inlier_ratio = 1.5; }},
      {"min_direction_spread", [](EgoVelocityOptions& o) { o.min_direction_spread = 0.0; }},
      {"doppler_ambiguity_mps", [](EgoVelocityOptions& o) { o.doppler_ambiguity_mps = -2.0; }},
      {"max_unwrap_folds", [](EgoVelocityOptions& o) { o.max_unwrap_folds = 0; }},
      {"prior_max_age", [](EgoVelocityOptions& o) { o.prior_max_age = Duration(-1); }},
  };
  for (const Case& c : cases) {
    EgoVelocityOptions options;
    c.spoil(options);
    std::string error;
    EXPECT_FALSE(options.IsValid(&error)) << c.field;
    EXPECT_NE(error.find(c.field), std::string::npos) << error;
    EXPECT_FALSE(options.IsValid(nullptr));
  }
}

TEST(EgoVelocityStatusTest, NamesAreFixedAndRoundTrip) {
  const std::vector<std::pair<EgoVelocityStatus, std::string>> names = {
      {EgoVelocityStatus::kOk, "ok"},
      {EgoVelocityStatus::kZero, "zero"},
      {EgoVelocityStatus::kTooFewPoints, "too_few_points"},
      {EgoVelocityStatus::kTooFewInliers, "too_few_inliers"},
      {EgoVelocityStatus::kLowInlierRatio, "low_inlier_ratio"},
      {EgoVelocityStatus::kIllConditioned, "ill_conditioned"},
  };
  for (const auto& [status, name] : names) {
    EXPECT_EQ(ToString(status), name);
    EXPECT_EQ(EgoVelocityStatusFromString(name), status);
  }
  EXPECT_FALSE(EgoVelocityStatusFromString("OK").has_value());
  EXPECT_TRUE(HasEstimate(EgoVelocityStatus::kOk));
  EXPECT_TRUE(HasEstimate(EgoVelocityStatus::kZero));
  EXPECT_FALSE(HasEstimate(EgoVelocityStatus::kIllConditioned));
}

}  // namespace
}  // namespace radcal::radar
