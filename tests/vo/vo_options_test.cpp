#include "radcal/vo/vo_options.hpp"

#include <gtest/gtest.h>

#include <string>

namespace radcal::vo {
namespace {

TEST(VoOptions, DefaultsAreValid) {
  std::string error;
  EXPECT_TRUE(VoOptions{}.IsValid(&error)) << error;
}

TEST(VoOptions, NamesTheFirstInvalidField) {
  std::string error;
  VoOptions even_window;
  even_window.klt_window_px = 20;
  EXPECT_FALSE(even_window.IsValid(&error));
  EXPECT_NE(error.find("klt_window_px"), std::string::npos) << error;

  VoOptions short_window;
  short_window.window_keyframes = 2;
  EXPECT_FALSE(short_window.IsValid(&error));
  EXPECT_NE(error.find("window_keyframes"), std::string::npos) << error;

  VoOptions fraction;
  fraction.keyframe_min_tracked_fraction = 1.5;
  EXPECT_FALSE(fraction.IsValid(nullptr));
}

}  // namespace
}  // namespace radcal::vo
