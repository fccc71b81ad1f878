#include "radcal/lcm_pose/pose_subscriber.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>
#include <radcal_test/heartbeat_t.hpp>
#include <thread>
#include <vector>

#include "radcal/lcm_pose/pose_publisher.hpp"
#include "radcal/platform/clock.hpp"
#include "temp_folder.hpp"

namespace radcal::lcm_pose {
namespace {

using namespace std::chrono_literals;
using Matrix6 = Eigen::Matrix<double, 6, 6>;

constexpr char kChannel[] = "TEST_CAMERA_POSE";

std::shared_ptr<LcmBus> MemoryBus() {
  Result<std::shared_ptr<LcmBus>> bus = LcmBus::Open("memq://");
  EXPECT_TRUE(bus.ok()) << bus.error().ToString();
  return bus.ok() ? *bus : nullptr;
}

PoseSubscriberOptions Options() {
  PoseSubscriberOptions options;
  options.channel = kChannel;
  return options;
}

std::unique_ptr<PoseSubscriber> StartOrDie(std::shared_ptr<LcmBus> bus,
                                           PoseSubscriberOptions options) {
  Result<std::unique_ptr<PoseSubscriber>> subscriber =
      PoseSubscriber::Start(std::move(bus), std::move(options));
  EXPECT_TRUE(subscriber.ok()) << subscriber.error().ToString();
  return subscriber.ok() ? std::move(subscriber).value() : nullptr;
}

PoseMessage GoodMessage(std::int64_t stamp_ns, std::uint32_t segment = 0) {
  StampedPose pose;
  pose.stamp = Timestamp(stamp_ns);
  const double s = static_cast<double>(stamp_ns) * 1e-3;
  pose.q_world_body =
      Eigen::Quaterniond(Eigen::AngleAxisd(0.1 * s, Eigen::Vector3d(0.3, 0.9, -0.2).normalized()));
  pose.p_world_body = Eigen::Vector3d(std::cos(s), std::sin(s), 0.01 * s);
  pose.segment = segment;
  return MakePoseMessage(pose, "map", "camera", true);
}

Matrix6 Covariance(double seed) {
  Matrix6 a;
  for (int r = 0; r < 6; ++r) {
    for (int c = 0; c < 6; ++c) a(r, c) = std::sin(seed + 5.0 * r + 2.0 * c);
  }
  const Matrix6 product = 1e-4 * (a * a.transpose()) + 1e-8 * Matrix6::Identity();
  return 0.5 * (product + product.transpose());  // exactly symmetric
}

/// Polls until `done` holds or 5 s pass: every wait in these tests is bounded.
template <typename Predicate>
bool WaitUntil(Predicate done) {
  const auto deadline = std::chrono::steady_clock::now() + 5s;
  while (!done()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(1ms);
  }
  return true;
}

TEST(PoseSubscriber, MemqRoundTripWithCovarianceAndSegments) {
  std::shared_ptr<LcmBus> bus = MemoryBus();
  ASSERT_TRUE(bus);
  std::unique_ptr<PoseSubscriber> subscriber = StartOrDie(bus, Options());
  ASSERT_TRUE(subscriber);

  // Segment 0, then a re-initialised segment 3 whose clock restarts below segment 0's stamps.
  std::vector<PoseMessage> sent;
  for (int i = 0; i < 10; ++i) sent.push_back(GoodMessage(1000 + 100 * i, 0));
  for (int i = 0; i < 10; ++i) sent.push_back(GoodMessage(50 + 100 * i, 3));
  for (std::size_t i = 0; i < sent.size(); i += 2)
    sent[i].covariance = Covariance(static_cast<double>(i));
  const Timestamp before = platform::MonotonicNow();
  for (const PoseMessage& message : sent) ASSERT_TRUE(PublishPose(*bus, kChannel, message).ok());

  for (const PoseMessage& message : sent) {
    ReceivedPose received;
    ASSERT_EQ(subscriber->Next(2s, &received), NextResult::kPose);
    const StampedPose& pose = received.pose;
    EXPECT_EQ(pose.stamp.ns(), message.stamp_ns);
    EXPECT_EQ(pose.segment, message.segment);
    EXPECT_EQ(pose.p_world_body, message.p_world_body);  // doubles cross LCM bit for bit
    // The sent quaternion is unit; normalising it again moves it by a few ulps at most.
    const Eigen::Vector4d q(pose.q_world_body.w(), pose.q_world_body.x(), pose.q_world_body.y(),
                            pose.q_world_body.z());
    EXPECT_LT((q - message.q_world_body_wxyz).cwiseAbs().maxCoeff(), 1e-15);
    ASSERT_EQ(pose.covariance.has_value(), message.covariance.has_value());
    if (pose.covariance) {
      EXPECT_EQ(*pose.covariance, *message.covariance);
    }
    EXPECT_TRUE(received.metric);
    EXPECT_GE(received.received, before);
  }
  ReceivedPose none;
  EXPECT_EQ(subscriber->Next(10ms, &none), NextResult::kTimeout);

  const PoseSubscriberStats stats = subscriber->stats();
  EXPECT_EQ(stats.received, 20u);
  EXPECT_EQ(stats.accepted, 20u);
  EXPECT_EQ(stats.delivered, 20u);
  EXPECT_EQ(stats.dropped, 0u);
  EXPECT_EQ(stats.rejected_total(), 0u);
  EXPECT_FALSE(stats.ended);
}

TEST(PoseSubscriber, BadMessagesAreCountedAndSkipped) {
  std::shared_ptr<LcmBus> bus = MemoryBus();
  ASSERT_TRUE(bus);
  PoseSubscriberOptions options = Options();
  options.validation.expected_body_frame = "camera";
  std::unique_ptr<PoseSubscriber> subscriber = StartOrDie(bus, options);
  ASSERT_TRUE(subscriber);
  const auto publish = [&bus](const PoseMessage& message) {
    ASSERT_TRUE(PublishPose(*bus, kChannel, message).ok());
  };

  publish(GoodMessage(1));
  PoseMessage nan = GoodMessage(2);
  nan.p_world_body.x() = std::numeric_limits<double>::quiet_NaN();
  publish(nan);
  PoseMessage zero_quaternion = GoodMessage(3);
  zero_quaternion.q_world_body_wxyz.setZero();
  publish(zero_quaternion);
  publish(GoodMessage(4));
  publish(GoodMessage(3));  // backwards
  PoseMessage indefinite = GoodMessage(5);
  indefinite.covariance = Matrix6::Identity();
  (*indefinite.covariance)(2, 5) = (*indefinite.covariance)(5, 2) = 1.5;  // eigenvalue -0.5
  publish(indefinite);
  radcal_test::heartbeat_t heartbeat;  // another type on the same channel
  heartbeat.stamp_ns = 5;
  heartbeat.sender = "ins";
  std::vector<std::uint8_t> heartbeat_bytes(static_cast<std::size_t>(heartbeat.getEncodedSize()));
  ASSERT_GT(heartbeat.encode(heartbeat_bytes.data(), 0, static_cast<int>(heartbeat_bytes.size())),
            0);
  ASSERT_TRUE(bus->Publish(kChannel, heartbeat_bytes.data(), heartbeat_bytes.size()).ok());
  const std::vector<std::uint8_t> whole = EncodePoseMessage(GoodMessage(5));
  ASSERT_TRUE(bus->Publish(kChannel, whole.data(), whole.size() / 2).ok());  // truncated
  publish(GoodMessage(6));
  publish(GoodMessage(6));  // duplicate
  PoseMessage imu = GoodMessage(7);
  imu.body_frame = "imu";
  publish(imu);
  PoseMessage monocular = GoodMessage(7);
  monocular.metric = false;
  publish(monocular);
  publish(GoodMessage(7));

  for (const std::int64_t expected : {1, 4, 6, 7}) {
    ReceivedPose received;
    ASSERT_EQ(subscriber->Next(2s, &received), NextResult::kPose) << expected;
    EXPECT_EQ(received.pose.stamp.ns(), expected);
  }
  ASSERT_TRUE(WaitUntil([&] { return subscriber->stats().received == 13; }));
  ReceivedPose none;
  EXPECT_EQ(subscriber->Next(10ms, &none), NextResult::kTimeout);

  const PoseSubscriberStats stats = subscriber->stats();
  EXPECT_EQ(stats.accepted, 4u);
  EXPECT_EQ(stats.delivered, 4u);
  EXPECT_EQ(stats.rejected_count(RejectReason::kNonFinite), 1u);
  EXPECT_EQ(stats.rejected_count(RejectReason::kBadQuaternion), 1u);
  EXPECT_EQ(stats.rejected_count(RejectReason::kStampNotIncreasing), 2u);
  EXPECT_EQ(stats.rejected_count(RejectReason::kBadCovariance), 1u);
  EXPECT_EQ(stats.rejected_count(RejectReason::kWrongType), 1u);
  EXPECT_EQ(stats.rejected_count(RejectReason::kMalformed), 1u);
  EXPECT_EQ(stats.rejected_count(RejectReason::kFrameMismatch), 1u);
  EXPECT_EQ(stats.rejected_count(RejectReason::kNotMetric), 1u);
  EXPECT_EQ(stats.received, stats.accepted + stats.rejected_total());
}

TEST(PoseSubscriber, OtherChannelsAreNotHeard) {
  std::shared_ptr<LcmBus> bus = MemoryBus();
  ASSERT_TRUE(bus);
  std::unique_ptr<PoseSubscriber> subscriber = StartOrDie(bus, Options());
  ASSERT_TRUE(subscriber);
  ASSERT_TRUE(PublishPose(*bus, "OTHER_POSE", GoodMessage(1)).ok());
  ASSERT_TRUE(PublishPose(*bus, kChannel, GoodMessage(2)).ok());
  ReceivedPose received;
  ASSERT_EQ(subscriber->Next(2s, &received), NextResult::kPose);
  EXPECT_EQ(received.pose.stamp.ns(), 2);
  EXPECT_EQ(subscriber->stats().received, 1u);
}

TEST(PoseSubscriber, FullQueueDropsTheOldest) {
  std::shared_ptr<LcmBus> bus = MemoryBus();
  ASSERT_TRUE(bus);
  PoseSubscriberOptions options = Options();
  options.queue_capacity = 3;
  std::unique_ptr<PoseSubscriber> subscriber = StartOrDie(bus, options);
  ASSERT_TRUE(subscriber);
  for (int i = 1; i <= 10; ++i) ASSERT_TRUE(PublishPose(*bus, kChannel, GoodMessage(i)).ok());
  ASSERT_TRUE(WaitUntil([&] { return subscriber->stats().accepted == 10; }));
  for (const std::int64_t expected : {8, 9, 10}) {
    ReceivedPose received;
    ASSERT_EQ(subscriber->Next(0ms, &received), NextResult::kPose);
    EXPECT_EQ(received.pose.stamp.ns(), expected);
  }
  ReceivedPose none;
  EXPECT_EQ(subscriber->Next(0ms, &none), NextResult::kTimeout);
  const PoseSubscriberStats stats = subscriber->stats();
  EXPECT_EQ(stats.dropped, 7u);
  EXPECT_EQ(stats.delivered, 3u);
  EXPECT_EQ(stats.accepted, stats.delivered + stats.dropped);
}

TEST(PoseSubscriber, CallbackGetsPosesOnTheSubscriberThread) {
  std::shared_ptr<LcmBus> bus = MemoryBus();
  ASSERT_TRUE(bus);
  std::mutex mutex;
  std::vector<std::int64_t> stamps;
  std::vector<std::thread::id> threads;
  PoseSubscriberOptions options = Options();
  options.on_pose = [&](const ReceivedPose& received) {
    std::lock_guard lock(mutex);
    stamps.push_back(received.pose.stamp.ns());
    threads.push_back(std::this_thread::get_id());
  };
  std::unique_ptr<PoseSubscriber> subscriber = StartOrDie(bus, options);
  ASSERT_TRUE(subscriber);
  for (int i = 1; i <= 5; ++i) ASSERT_TRUE(PublishPose(*bus, kChannel, GoodMessage(i)).ok());
  ASSERT_TRUE(WaitUntil([&] { return subscriber->stats().delivered == 5; }));
  subscriber.reset();  // joins the thread: the vectors are complete and no longer written
  EXPECT_EQ(stamps, (std::vector<std::int64_t>{1, 2, 3, 4, 5}));
  for (const std::thread::id id : threads) EXPECT_NE(id, std::this_thread::get_id());
}

TEST(PoseSubscriber, StopEndsAWaitingNextAtOnce) {
  std::shared_ptr<LcmBus> bus = MemoryBus();
  ASSERT_TRUE(bus);
  std::unique_ptr<PoseSubscriber> subscriber = StartOrDie(bus, Options());
  ASSERT_TRUE(subscriber);
  std::thread stopper([&] {
    std::this_thread::sleep_for(50ms);
    subscriber->RequestStop();
  });
  const auto start = std::chrono::steady_clock::now();
  ReceivedPose received;
  EXPECT_EQ(subscriber->Next(10s, &received), NextResult::kStopped);
  stopper.join();
  subscriber.reset();
  // The subscriber thread sleeps in poll() with no timeout: only the stop signal can end it.
  EXPECT_LT(std::chrono::steady_clock::now() - start, 2s);
}

TEST(PoseSubscriber, DestroyingAnIdleSubscriberIsImmediate) {
  std::shared_ptr<LcmBus> bus = MemoryBus();
  ASSERT_TRUE(bus);
  std::unique_ptr<PoseSubscriber> subscriber = StartOrDie(bus, Options());
  ASSERT_TRUE(subscriber);
  std::this_thread::sleep_for(20ms);  // let the thread reach poll()
  const auto start = std::chrono::steady_clock::now();
  subscriber.reset();
  EXPECT_LT(std::chrono::steady_clock::now() - start, 1s);
}

TEST(PoseSubscriber, OneDispatcherPerBus) {
  std::shared_ptr<LcmBus> bus = MemoryBus();
  ASSERT_TRUE(bus);
  std::unique_ptr<PoseSubscriber> first = StartOrDie(bus, Options());
  ASSERT_TRUE(first);
  Result<std::unique_ptr<PoseSubscriber>> second = PoseSubscriber::Start(bus, Options());
  ASSERT_FALSE(second.ok());
  EXPECT_EQ(second.error().code, ErrorCode::kFailedPrecondition);
  first.reset();
  // Released with the first one; and the old subscription is gone: no pose reaches a dead object.
  std::unique_ptr<PoseSubscriber> third = StartOrDie(bus, Options());
  ASSERT_TRUE(third);
  ASSERT_TRUE(PublishPose(*bus, kChannel, GoodMessage(1)).ok());
  ReceivedPose received;
  ASSERT_EQ(third->Next(2s, &received), NextResult::kPose);
  EXPECT_EQ(third->stats().received, 1u);
}

TEST(PoseSubscriber, InvalidOptionsAreRefusedWithEveryReason) {
  std::shared_ptr<LcmBus> bus = MemoryBus();
  ASSERT_TRUE(bus);
  PoseSubscriberOptions options;
  options.channel = "";
  options.queue_capacity = 0;
  options.validation.quaternion_norm_tolerance = 2.0;
  Result<std::unique_ptr<PoseSubscriber>> subscriber = PoseSubscriber::Start(bus, options);
  ASSERT_FALSE(subscriber.ok());
  EXPECT_EQ(subscriber.error().code, ErrorCode::kInvalidArgument);
  const std::string& message = subscriber.error().message;
  EXPECT_NE(message.find("channel"), std::string::npos) << message;
  EXPECT_NE(message.find("queue_capacity"), std::string::npos) << message;
  EXPECT_NE(message.find("quaternion_norm_tolerance"), std::string::npos) << message;
  // The refused subscriber did not keep the bus.
  EXPECT_TRUE(StartOrDie(bus, Options()));
}

// An LCM log (what lcm-logger records from a running SLAM) replayed through the file:// provider:
// every pose arrives, and the end of the log ends the stream.
TEST(PoseSubscriber, ReplaysAnLcmLogAndEndsWithIt) {
  const radcal::testing::TempFolder folder;
  const std::string log = (folder.path() / "poses.lcmlog").string();
  {
    Result<std::shared_ptr<LcmBus>> writer = LcmBus::Open("file://" + log + "?mode=w");
    ASSERT_TRUE(writer.ok()) << writer.error().ToString();
    for (int i = 1; i <= 5; ++i) ASSERT_TRUE(PublishPose(**writer, kChannel, GoodMessage(i)).ok());
    PoseMessage nan = GoodMessage(6);
    nan.q_world_body_wxyz[0] = std::numeric_limits<double>::quiet_NaN();
    ASSERT_TRUE(PublishPose(**writer, kChannel, nan).ok());
  }
  Result<std::shared_ptr<LcmBus>> reader = LcmBus::Open("file://" + log + "?speed=0");
  ASSERT_TRUE(reader.ok()) << reader.error().ToString();
  std::unique_ptr<PoseSubscriber> subscriber = StartOrDie(*reader, Options());
  ASSERT_TRUE(subscriber);
  for (const std::int64_t expected : {1, 2, 3, 4, 5}) {
    ReceivedPose received;
    ASSERT_EQ(subscriber->Next(2s, &received), NextResult::kPose);
    EXPECT_EQ(received.pose.stamp.ns(), expected);
  }
  ReceivedPose none;
  EXPECT_EQ(subscriber->Next(2s, &none), NextResult::kEnded);
  const PoseSubscriberStats stats = subscriber->stats();
  EXPECT_TRUE(stats.ended);
  EXPECT_EQ(stats.received, 6u);
  EXPECT_EQ(stats.rejected_count(RejectReason::kNonFinite), 1u);
}

TEST(LcmBus, UnknownProviderIsRefused) {
  Result<std::shared_ptr<LcmBus>> bus = LcmBus::Open("nonsense://nowhere");
  ASSERT_FALSE(bus.ok());
  EXPECT_EQ(bus.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(bus.error().message.find("nonsense://nowhere"), std::string::npos);
}

TEST(PoseSubscriber, NextResultsHaveNames) {
  EXPECT_STREQ(ToString(NextResult::kPose), "pose");
  EXPECT_STREQ(ToString(NextResult::kTimeout), "timeout");
  EXPECT_STREQ(ToString(NextResult::kEnded), "ended");
  EXPECT_STREQ(ToString(NextResult::kStopped), "stopped");
}

}  // namespace
}  // namespace radcal::lcm_pose
