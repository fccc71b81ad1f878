#include "radcal/camera_capture/frame_queue.hpp"

#include <cassert>
#include <utility>

namespace radcal::camera_capture {

const char* ToString(OverflowPolicy policy) {
  switch (policy) {
    case OverflowPolicy::kDropOldest:
      return "drop-oldest";
    case OverflowPolicy::kWaitForRoom:
      return "wait-for-room";
  }
  return "unknown";
}

FrameQueue::FrameQueue(std::size_t capacity, OverflowPolicy policy)
    : capacity_(capacity), policy_(policy) {
  assert(capacity_ >= 1);
}

PushResult FrameQueue::Push(CapturedFrame frame) {
  std::unique_lock lock(mutex_);
  if (policy_ == OverflowPolicy::kWaitForRoom) {
    not_full_.wait(lock, [this] { return closed_ || frames_.size() < capacity_; });
  }
  if (closed_) return PushResult::kClosed;
  const bool dropped_oldest = frames_.size() >= capacity_;  // only under kDropOldest
  if (dropped_oldest) {
    frames_.pop_front();
    ++dropped_;
  }
  frames_.push_back(std::move(frame));
  lock.unlock();
  not_empty_.notify_one();
  return dropped_oldest ? PushResult::kQueuedDroppedOldest : PushResult::kQueued;
}

PopResult FrameQueue::Pop(Duration timeout, CapturedFrame* frame) {
  assert(frame != nullptr && timeout >= Duration(0));
  std::unique_lock lock(mutex_);
  if (!not_empty_.wait_for(lock, timeout, [this] { return closed_ || !frames_.empty(); })) {
    return PopResult::kTimeout;
  }
  if (frames_.empty()) return PopResult::kClosed;
  *frame = std::move(frames_.front());
  frames_.pop_front();
  lock.unlock();
  not_full_.notify_one();
  return PopResult::kFrame;
}

void FrameQueue::Close() {
  {
    const std::lock_guard lock(mutex_);
    closed_ = true;
  }
  not_empty_.notify_all();
  not_full_.notify_all();
}

std::size_t FrameQueue::size() const {
  const std::lock_guard lock(mutex_);
  return frames_.size();
}

std::uint64_t FrameQueue::dropped() const {
  const std::lock_guard lock(mutex_);
  return dropped_;
}

}  // namespace radcal::camera_capture
