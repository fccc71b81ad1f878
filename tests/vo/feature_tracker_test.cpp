#include "radcal/vo/feature_tracker.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <set>

namespace radcal::vo {
namespace {

// A corner-rich texture: uniform noise blurred at two scales.
cv::Mat Texture(int width, int height, std::uint64_t seed) {
  cv::Mat noise(height, width, CV_32F);
  cv::RNG rng(seed);
  rng.fill(noise, cv::RNG::UNIFORM, 0.0, 255.0);
  cv::Mat coarse;
  cv::Mat fine;
  cv::GaussianBlur(noise, coarse, cv::Size(0, 0), 4.0);
  cv::GaussianBlur(noise, fine, cv::Size(0, 0), 1.5);
  cv::Mat mixed = 3.0 * (coarse - 127.5) + 1.5 * (fine - 127.5) + 127.5;
  cv::Mat out;
  mixed.convertTo(out, CV_8U);
  return out;
}

// The image content moved by (dx, dy): out(x, y) = in(x - dx, y - dy), bilinear.
cv::Mat Shifted(const cv::Mat& image, double dx, double dy) {
  const cv::Matx23d shift(1.0, 0.0, dx, 0.0, 1.0, dy);
  cv::Mat out;
  cv::warpAffine(image, out, shift, image.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
  return out;
}

TEST(FeatureTracker, FollowsASubPixelShiftOfTheImage) {
  const VoOptions options;
  FeatureTracker tracker(options);
  const cv::Mat first = Texture(640, 480, 1);
  tracker.Track(first);
  const std::size_t added = tracker.Replenish();
  // A dense texture has a corner in every cell of the 16 x 12 grid (minus edge margins).
  EXPECT_GE(added, 180U);
  EXPECT_EQ(tracker.size(), added);
  const std::vector<cv::Point2f> before = tracker.pixels();
  const std::vector<TrackId> ids_before = tracker.ids();

  const double dx = 3.37;
  const double dy = -1.81;
  tracker.Track(Shifted(first, dx, dy));
  // Tracks that the shift carries into the border margin are dropped; the rest survive.
  EXPECT_GE(tracker.size(), added * 9 / 10);
  std::size_t j = 0;
  for (std::size_t i = 0; i < tracker.size(); ++i) {
    while (ids_before[j] != tracker.ids()[i]) ++j;  // ids keep their order
    const cv::Point2f moved = tracker.pixels()[i] - before[j];
    // KLT on a noiseless bilinear shift: a few hundredths of a pixel.
    EXPECT_NEAR(moved.x, dx, 0.05) << before[j];
    EXPECT_NEAR(moved.y, dy, 0.05) << before[j];
  }
}

TEST(FeatureTracker, DropsTracksThatFailTheForwardBackwardCheck) {
  // An unrelated image: LK converges somewhere for many tracks, but seldom back to where it
  // started. Without the check (an unbounded round-trip error) far more tracks would survive.
  VoOptions unchecked_options;
  unchecked_options.forward_backward_max_px = 1e9;
  FeatureTracker checked(VoOptions{});
  FeatureTracker unchecked(unchecked_options);
  for (FeatureTracker* tracker : {&checked, &unchecked}) {
    tracker->Track(Texture(640, 480, 2));
    ASSERT_GT(tracker->Replenish(), 150U);
    tracker->Track(Texture(640, 480, 3));
  }
  std::printf("unrelated image: %zu tracks survive with the check, %zu without\n", checked.size(),
              unchecked.size());
  EXPECT_LT(checked.size(), 20U);  // chance alignments of the two textures: 11 of ~190 here
  EXPECT_GT(unchecked.size(), 3 * checked.size());
}

TEST(FeatureTracker, FindsNoCornersInABlankNoisyView) {
  FeatureTracker tracker(VoOptions{});
  cv::Mat blank(480, 640, CV_8UC1);
  cv::RNG rng(4);
  rng.fill(blank, cv::RNG::NORMAL, 30.0, 2.0);
  tracker.Track(blank);
  EXPECT_EQ(tracker.Replenish(), 0U);
}

TEST(FeatureTracker, NeverReusesTrackIds) {
  FeatureTracker tracker(VoOptions{});
  const cv::Mat image = Texture(640, 480, 5);
  tracker.Track(image);
  tracker.Replenish();
  std::set<TrackId> seen(tracker.ids().begin(), tracker.ids().end());
  const std::size_t first = seen.size();
  tracker.ClearTracks();
  EXPECT_EQ(tracker.size(), 0U);
  tracker.Replenish();
  for (const TrackId id : tracker.ids()) EXPECT_TRUE(seen.insert(id).second) << id;
  EXPECT_EQ(seen.size(), 2 * first);
}

TEST(FeatureTracker, ReplenishesOnlyEmptyCells) {
  FeatureTracker tracker(VoOptions{});
  tracker.Track(Texture(640, 480, 6));
  const std::size_t added = tracker.Replenish();
  EXPECT_EQ(tracker.Replenish(), 0U);  // every cell that can hold a corner has one
  // Drop the tracks of the left half: only those cells are refilled.
  std::vector<bool> keep(tracker.size());
  for (std::size_t i = 0; i < tracker.size(); ++i) keep[i] = tracker.pixels()[i].x >= 320.0F;
  tracker.Filter(keep);
  const std::size_t kept = tracker.size();
  const std::size_t refilled = tracker.Replenish();
  EXPECT_EQ(kept + refilled, added);
  for (std::size_t i = kept; i < tracker.size(); ++i) EXPECT_LT(tracker.pixels()[i].x, 330.0F);
}

}  // namespace
}  // namespace radcal::vo
