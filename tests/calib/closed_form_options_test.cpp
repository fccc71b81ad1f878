#include "radcal/calib/closed_form_options.hpp"

#include <gtest/gtest.h>

#include <string>

namespace radcal::calib {
namespace {

TEST(ClosedFormOptionsTest, DefaultsAreValidAndDescribed) {
  const ClosedFormOptions options;
  std::string error;
  EXPECT_TRUE(options.IsValid(&error)) << error;
  const std::string text = options.Describe();
  EXPECT_NE(text.find("time_offset_window_s = 0.25"), std::string::npos) << text;
  EXPECT_NE(text.find("metric = false"), std::string::npos) << text;
}

TEST(ClosedFormOptionsTest, EachInvalidFieldIsNamed) {
  auto message_of = [](const ClosedFormOptions& options) {
    std::string error;
    EXPECT_FALSE(options.IsValid(&error));
    return error;
  };
  ClosedFormOptions o;
  o.time_offset_grid_step = Duration(0);
  EXPECT_NE(message_of(o).find("time_offset_grid_step"), std::string::npos);
  o = {};
  o.velocity_sigma_floor_mps = -1.0;
  EXPECT_NE(message_of(o).find("velocity_sigma_floor_mps"), std::string::npos);
  o = {};
  o.min_frames = 5;
  EXPECT_NE(message_of(o).find("min_frames"), std::string::npos);
  o = {};
  o.max_translation_sigma_m = 0.0;
  EXPECT_NE(message_of(o).find("sigma"), std::string::npos);
  o = {};
  o.linear_iterations = 0;
  EXPECT_NE(message_of(o).find("linear_iterations"), std::string::npos);
}

}  // namespace
}  // namespace radcal::calib
