// The live LCM pose source over real LCM (the in-process memq:// provider: publisher and source
// share one bus): poses stamped on a source clock a large constant away from the host's, published
// with random delays, must come out on host CLOCK_MONOTONIC within the jitter floor of the instant
// they were taken; bad messages are counted and never stop the source.
#include <gtest/gtest.h>
#include <time.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include "radcal/lcm_pose/pose_message.hpp"
#include "radcal/platform/clock.hpp"
#include "radcal/sources/live_pose_sources.hpp"

namespace radcal::sources {
namespace {

constexpr std::int64_t kMs = 1'000'000;
constexpr std::int64_t kSourceClockOffsetNs = 1'000'000LL * 1'000'000'000LL;  // 11.6 days
constexpr char kChannel[] = "RADCAL_TEST_POSE";

void SleepUntil(Timestamp deadline) {
  timespec ts{};
  ts.tv_sec = deadline.ns() / 1'000'000'000;
  ts.tv_nsec = deadline.ns() % 1'000'000'000;
  while (::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

lcm_pose::PoseMessage PoseAt(Timestamp source_stamp, int k) {
  StampedPose pose;
  pose.stamp = source_stamp;
  pose.p_world_body = Eigen::Vector3d(0.01 * k, 0.0, 1.0);
  return lcm_pose::MakePoseMessage(pose, "map", "camera", /*metric=*/true);
}

bool Publish(lcm_pose::LcmBus& bus, const lcm_pose::PoseMessage& message) {
  const std::vector<std::uint8_t> bytes = lcm_pose::EncodePoseMessage(message);
  return bus.Publish(kChannel, bytes.data(), bytes.size()).ok();
}

TEST(LiveLcmPoseSourceTest, PosesOnAForeignClockAreMappedOntoTheHostClockByArrival) {
  Result<std::shared_ptr<lcm_pose::LcmBus>> bus = lcm_pose::LcmBus::Open("memq://");
  ASSERT_TRUE(bus.ok()) << bus.error().ToString();
  LcmPoseSourceOptions options;
  options.subscriber.channel = kChannel;
  options.capacity = 1024;
  Result<std::unique_ptr<CameraPoseSource>> source = OpenLcmPoseSource(*bus, options);
  ASSERT_TRUE(source.ok()) << source.error().ToString();

  // 100 Hz for 3 s; each pose is published 0..4 ms after it was taken.
  constexpr int kPoses = 300;
  std::mt19937 rng(11);
  std::uniform_int_distribution<std::int64_t> delay_ns(0, 4 * kMs);
  std::vector<Timestamp> truth;
  const Timestamp start = platform::MonotonicNow() + Duration(20 * kMs);
  for (int k = 0; k < kPoses; ++k) {
    const Timestamp taken = start + Duration(k * 10 * kMs);
    truth.push_back(taken);
    SleepUntil(taken + Duration(delay_ns(rng)));
    ASSERT_TRUE(Publish(**bus, PoseAt(Timestamp(taken.ns() + kSourceClockOffsetNs), k)));
  }
  // A NaN pose and a pose from the past are refused and counted.
  lcm_pose::PoseMessage nan = PoseAt(Timestamp(truth.back().ns() + kSourceClockOffsetNs + kMs), 0);
  nan.p_world_body.x() = std::numeric_limits<double>::quiet_NaN();
  ASSERT_TRUE(Publish(**bus, nan));
  ASSERT_TRUE(Publish(**bus, PoseAt(Timestamp(truth.front().ns() + kSourceClockOffsetNs), 0)));

  std::vector<StampedPose> poses;
  StampedPose pose;
  while (poses.size() < static_cast<std::size_t>(kPoses) &&
         (*source)->Next(std::chrono::seconds(2), &pose) == NextResult::kItem) {
    poses.push_back(pose);
  }
  ASSERT_EQ(poses.size(), static_cast<std::size_t>(kPoses));
  double worst_ms = 0;
  for (int k = 20; k < kPoses; ++k) {  // the first 0.2 s find the envelope
    const double error_ms = static_cast<double>((poses[k].stamp - truth[k]).count()) / kMs;
    worst_ms = std::max(worst_ms, std::abs(error_ms));
    EXPECT_NEAR(poses[k].p_world_body.x(), 0.01 * k, 1e-12);
  }
  // Without mapping the stamps would be 11.6 days off; with arrival alone up to 4 ms of jitter.
  EXPECT_LT(worst_ms, 1.5);
  (*source)->Stop();
  const SourceHealth health = (*source)->Health();
  EXPECT_EQ(health.errors.at("rejected_non_finite"), 1u);
  EXPECT_EQ(health.errors.at("rejected_stamp_not_increasing"), 1u);
  EXPECT_EQ(health.errors.count("clock_restarts"), 0u);
}

TEST(LiveLcmPoseSourceTest, InvalidClockOptionsAreRefused) {
  Result<std::shared_ptr<lcm_pose::LcmBus>> bus = lcm_pose::LcmBus::Open("memq://");
  ASSERT_TRUE(bus.ok());
  LcmPoseSourceOptions options;
  options.clock.min_bins = 0;
  Result<std::unique_ptr<CameraPoseSource>> source = OpenLcmPoseSource(*bus, options);
  ASSERT_FALSE(source.ok());
  EXPECT_NE(source.error().message.find("min_bins"), std::string::npos);
}

}  // namespace
}  // namespace radcal::sources
