#include "radcal/camera_capture/frame_queue.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <future>
#include <thread>

namespace radcal::camera_capture {
namespace {

using namespace std::chrono_literals;

CapturedFrame Numbered(std::uint64_t sequence) {
  CapturedFrame frame;
  frame.sequence = sequence;
  frame.stamp = Timestamp(static_cast<std::int64_t>(sequence) * 1000);
  frame.image = cv::Mat(2, 2, CV_8UC1, cv::Scalar(0));
  return frame;
}

TEST(FrameQueueTest, DropOldestKeepsTheNewestFramesInOrder) {
  FrameQueue queue(3, OverflowPolicy::kDropOldest);
  for (std::uint64_t i = 0; i < 3; ++i) EXPECT_EQ(queue.Push(Numbered(i)), PushResult::kQueued);
  EXPECT_EQ(queue.Push(Numbered(3)), PushResult::kQueuedDroppedOldest);
  EXPECT_EQ(queue.Push(Numbered(4)), PushResult::kQueuedDroppedOldest);
  EXPECT_EQ(queue.size(), 3u);
  EXPECT_EQ(queue.dropped(), 2u);
  for (std::uint64_t expected : {2u, 3u, 4u}) {
    CapturedFrame frame;
    ASSERT_EQ(queue.Pop(0ms, &frame), PopResult::kFrame);
    EXPECT_EQ(frame.sequence, expected);
  }
  CapturedFrame frame;
  EXPECT_EQ(queue.Pop(0ms, &frame), PopResult::kTimeout);
}

TEST(FrameQueueTest, PopTimesOutWhenNothingArrives) {
  FrameQueue queue(2, OverflowPolicy::kDropOldest);
  CapturedFrame frame;
  const auto start = std::chrono::steady_clock::now();
  EXPECT_EQ(queue.Pop(30ms, &frame), PopResult::kTimeout);
  // A condition variable never returns before its timeout unless woken (spurious wake-ups are
  // absorbed by the predicate).
  EXPECT_GE(std::chrono::steady_clock::now() - start, 30ms);
}

TEST(FrameQueueTest, WaitForRoomBlocksTheProducerInsteadOfDropping) {
  FrameQueue queue(1, OverflowPolicy::kWaitForRoom);
  ASSERT_EQ(queue.Push(Numbered(0)), PushResult::kQueued);
  auto second = std::async(std::launch::async, [&queue] { return queue.Push(Numbered(1)); });
  EXPECT_EQ(second.wait_for(50ms), std::future_status::timeout) << "the producer did not wait";
  CapturedFrame frame;
  ASSERT_EQ(queue.Pop(0ms, &frame), PopResult::kFrame);
  EXPECT_EQ(frame.sequence, 0u);
  EXPECT_EQ(second.get(), PushResult::kQueued);
  ASSERT_EQ(queue.Pop(1s, &frame), PopResult::kFrame);
  EXPECT_EQ(frame.sequence, 1u);
  EXPECT_EQ(queue.dropped(), 0u);
}

TEST(FrameQueueTest, CloseDrainsQueuedFramesThenReportsClosed) {
  FrameQueue queue(4, OverflowPolicy::kDropOldest);
  ASSERT_EQ(queue.Push(Numbered(7)), PushResult::kQueued);
  queue.Close();
  EXPECT_EQ(queue.Push(Numbered(8)), PushResult::kClosed);
  CapturedFrame frame;
  ASSERT_EQ(queue.Pop(0ms, &frame), PopResult::kFrame);
  EXPECT_EQ(frame.sequence, 7u);
  EXPECT_EQ(queue.Pop(1s, &frame), PopResult::kClosed);
}

TEST(FrameQueueTest, CloseWakesABlockedConsumerAndABlockedProducer) {
  FrameQueue empty(1, OverflowPolicy::kWaitForRoom);
  auto consumer = std::async(std::launch::async, [&empty] {
    CapturedFrame frame;
    return empty.Pop(10s, &frame);
  });
  FrameQueue full(1, OverflowPolicy::kWaitForRoom);
  ASSERT_EQ(full.Push(Numbered(0)), PushResult::kQueued);
  auto producer = std::async(std::launch::async, [&full] { return full.Push(Numbered(1)); });
  std::this_thread::sleep_for(20ms);
  empty.Close();
  full.Close();
  ASSERT_EQ(consumer.wait_for(2s), std::future_status::ready);
  ASSERT_EQ(producer.wait_for(2s), std::future_status::ready);
  EXPECT_EQ(consumer.get(), PopResult::kClosed);
  EXPECT_EQ(producer.get(), PushResult::kClosed);
}

}  // namespace
}  // namespace radcal::camera_capture
