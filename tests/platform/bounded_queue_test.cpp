#include "radcal/platform/bounded_queue.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <future>
#include <string>

namespace radcal::platform {
namespace {

using namespace std::chrono_literals;

TEST(BoundedQueueTest, DropOldestKeepsTheNewestItemsInOrderAndCountsTheDrops) {
  BoundedQueue<int> queue(3, OverflowPolicy::kDropOldest);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(queue.Push(i), PushResult::kQueued);
  EXPECT_EQ(queue.Push(3), PushResult::kQueuedDroppedOldest);
  EXPECT_EQ(queue.Push(4), PushResult::kQueuedDroppedOldest);
  EXPECT_EQ(queue.size(), 3u);
  EXPECT_EQ(queue.dropped(), 2u);
  EXPECT_EQ(queue.pushed(), 5u);
  for (int expected : {2, 3, 4}) {
    int item = -1;
    ASSERT_EQ(queue.Pop(0ms, &item), PopResult::kItem);
    EXPECT_EQ(item, expected);
  }
  int item = -1;
  EXPECT_EQ(queue.Pop(0ms, &item), PopResult::kTimeout);
}

TEST(BoundedQueueTest, WaitForRoomBlocksTheProducerInsteadOfDropping) {
  BoundedQueue<std::string> queue(1, OverflowPolicy::kWaitForRoom);
  ASSERT_EQ(queue.Push("first"), PushResult::kQueued);
  auto second = std::async(std::launch::async, [&queue] { return queue.Push("second"); });
  EXPECT_EQ(second.wait_for(50ms), std::future_status::timeout) << "the producer did not wait";
  std::string item;
  ASSERT_EQ(queue.Pop(0ms, &item), PopResult::kItem);
  EXPECT_EQ(item, "first");
  EXPECT_EQ(second.get(), PushResult::kQueued);
  ASSERT_EQ(queue.Pop(1s, &item), PopResult::kItem);
  EXPECT_EQ(item, "second");
  EXPECT_EQ(queue.dropped(), 0u);
}

TEST(BoundedQueueTest, CloseDrainsQueuedItemsThenReportsClosed) {
  BoundedQueue<int> queue(4, OverflowPolicy::kDropOldest);
  ASSERT_EQ(queue.Push(7), PushResult::kQueued);
  queue.Close();
  EXPECT_TRUE(queue.closed());
  EXPECT_EQ(queue.Push(8), PushResult::kClosed);
  int item = -1;
  ASSERT_EQ(queue.Pop(0ms, &item), PopResult::kItem);
  EXPECT_EQ(item, 7);
  EXPECT_EQ(queue.Pop(1s, &item), PopResult::kClosed);
}

TEST(BoundedQueueTest, CloseWakesABlockedConsumerAndABlockedProducer) {
  BoundedQueue<int> empty(1, OverflowPolicy::kWaitForRoom);
  auto consumer = std::async(std::launch::async, [&empty] {
    int item = -1;
    return empty.Pop(10s, &item);
  });
  BoundedQueue<int> full(1, OverflowPolicy::kWaitForRoom);
  ASSERT_EQ(full.Push(0), PushResult::kQueued);
  auto producer = std::async(std::launch::async, [&full] { return full.Push(1); });
  empty.Close();
  full.Close();
  ASSERT_EQ(consumer.wait_for(5s), std::future_status::ready);
  ASSERT_EQ(producer.wait_for(5s), std::future_status::ready);
  EXPECT_EQ(consumer.get(), PopResult::kClosed);
  EXPECT_EQ(producer.get(), PushResult::kClosed);
}

TEST(BoundedQueueTest, PolicyNames) {
  EXPECT_STREQ(ToString(OverflowPolicy::kDropOldest), "drop-oldest");
  EXPECT_STREQ(ToString(OverflowPolicy::kWaitForRoom), "wait-for-room");
}

}  // namespace
}  // namespace radcal::platform
