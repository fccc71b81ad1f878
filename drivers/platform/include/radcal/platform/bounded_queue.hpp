// BoundedQueue: the one hand-over between a producer thread and a consumer thread.
//
// A sensor does not wait for its consumer. If the consumer (the estimator, visual odometry) falls
// behind, items pile up; an unbounded queue would grow until memory runs out and, worse, would
// hand over ever older data. The queue holds at most `capacity` items and, when full, the
// overflow policy decides:
//   kDropOldest   (live sources) the oldest queued item is dropped to make room. The producer
//                 never blocks, so a driver's own buffers never overflow, and the consumer always
//                 gets the freshest data; every drop is counted.
//   kWaitForRoom  (recordings replayed) the producer waits until the consumer takes an item.
//                 Nothing is dropped; a file is read exactly as fast as it is consumed.
// Close() ends the stream: pushes fail from then on, pops return the items still queued and then
// kClosed. All calls are thread-safe; one producer and one consumer is the intended use.
#pragma once

#include <cassert>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <mutex>
#include <utility>

#include "radcal/core/time.hpp"

namespace radcal::platform {

enum class OverflowPolicy { kDropOldest, kWaitForRoom };

/// "drop-oldest" or "wait-for-room".
const char* ToString(OverflowPolicy policy);

enum class PushResult {
  kQueued,               // the item is in the queue
  kQueuedDroppedOldest,  // the item is in the queue; the oldest one was dropped for it
  kClosed,               // the queue was closed (before or while waiting for room): item discarded
};

enum class PopResult {
  kItem,     // *item holds the oldest queued item
  kTimeout,  // nothing arrived within the timeout
  kClosed,   // closed and empty: no item will ever come
};

template <typename T>
class BoundedQueue {
 public:
  /// capacity >= 1 (asserted).
  BoundedQueue(std::size_t capacity, OverflowPolicy policy) : capacity_(capacity), policy_(policy) {
    assert(capacity_ >= 1);
  }

  PushResult Push(T item) {
    std::unique_lock lock(mutex_);
    if (policy_ == OverflowPolicy::kWaitForRoom) {
      not_full_.wait(lock, [this] { return closed_ || items_.size() < capacity_; });
    }
    if (closed_) return PushResult::kClosed;
    const bool dropped_oldest = items_.size() >= capacity_;  // only under kDropOldest
    if (dropped_oldest) {
      items_.pop_front();
      ++dropped_;
    }
    items_.push_back(std::move(item));
    ++pushed_;
    lock.unlock();
    not_empty_.notify_one();
    return dropped_oldest ? PushResult::kQueuedDroppedOldest : PushResult::kQueued;
  }

  /// Waits up to `timeout` (>= 0) for an item.
  PopResult Pop(Duration timeout, T* item) {
    assert(item != nullptr && timeout >= Duration(0));
    std::unique_lock lock(mutex_);
    if (!not_empty_.wait_for(lock, timeout, [this] { return closed_ || !items_.empty(); })) {
      return PopResult::kTimeout;
    }
    if (items_.empty()) return PopResult::kClosed;
    *item = std::move(items_.front());
    items_.pop_front();
    lock.unlock();
    not_full_.notify_one();
    return PopResult::kItem;
  }

  /// Ends the stream and wakes every waiting Push() and Pop().
  void Close() {
    {
      const std::lock_guard lock(mutex_);
      closed_ = true;
    }
    not_empty_.notify_all();
    not_full_.notify_all();
  }

  std::size_t size() const {
    const std::lock_guard lock(mutex_);
    return items_.size();
  }
  /// Items pushed out of the full queue (kDropOldest only).
  std::uint64_t dropped() const {
    const std::lock_guard lock(mutex_);
    return dropped_;
  }
  /// Items ever accepted by Push (dropped ones included).
  std::uint64_t pushed() const {
    const std::lock_guard lock(mutex_);
    return pushed_;
  }
  bool closed() const {
    const std::lock_guard lock(mutex_);
    return closed_;
  }
  std::size_t capacity() const { return capacity_; }
  OverflowPolicy policy() const { return policy_; }

 private:
  const std::size_t capacity_;
  const OverflowPolicy policy_;
  mutable std::mutex mutex_;
  std::condition_variable not_empty_;
  std::condition_variable not_full_;
  std::deque<T> items_;
  std::uint64_t dropped_ = 0;
  std::uint64_t pushed_ = 0;
  bool closed_ = false;
};

}  // namespace radcal::platform
