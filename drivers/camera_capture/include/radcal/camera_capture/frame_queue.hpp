// FrameQueue: the bounded hand-over between the capture thread and the consumer.
//
// A camera does not wait for its consumer. If the consumer (visual odometry, a fiducial detector)
// falls behind, frames pile up; an unbounded queue would grow until memory runs out and, worse,
// would hand over ever older frames. The queue holds at most `capacity` frames and, when full, the
// overflow policy decides:
//   kDropOldest   (live sources) the oldest queued frame is dropped to make room. The producer
//                 never blocks, so the camera's own buffers never overflow, and the consumer
//                 always gets the freshest frames; the gap shows in CapturedFrame::sequence.
//   kWaitForRoom  (recordings processed offline) the producer waits until the consumer takes a
//                 frame. Nothing is dropped; a file is read exactly as fast as it is consumed.
// Close() ends the stream: pushes fail from then on, pops return the frames still queued and then
// kClosed. All calls are thread-safe; one producer and one consumer is the intended use.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <mutex>

#include "radcal/camera_capture/captured_frame.hpp"
#include "radcal/core/time.hpp"

namespace radcal::camera_capture {

enum class OverflowPolicy { kDropOldest, kWaitForRoom };

/// "drop-oldest" or "wait-for-room".
const char* ToString(OverflowPolicy policy);

enum class PushResult {
  kQueued,               // the frame is in the queue
  kQueuedDroppedOldest,  // the frame is in the queue; the oldest one was dropped for it
  kClosed,               // the queue was closed (before or while waiting for room): frame discarded
};

enum class PopResult {
  kFrame,    // *frame holds the oldest queued frame
  kTimeout,  // nothing arrived within the timeout
  kClosed,   // closed and empty: no frame will ever come
};

class FrameQueue {
 public:
  /// capacity >= 1 (asserted).
  FrameQueue(std::size_t capacity, OverflowPolicy policy);

  PushResult Push(CapturedFrame frame);
  /// Waits up to `timeout` (>= 0) for a frame.
  PopResult Pop(Duration timeout, CapturedFrame* frame);
  /// Ends the stream and wakes every waiting Push() and Pop().
  void Close();

  std::size_t size() const;
  std::uint64_t dropped() const;
  std::size_t capacity() const { return capacity_; }
  OverflowPolicy policy() const { return policy_; }

 private:
  const std::size_t capacity_;
  const OverflowPolicy policy_;
  mutable std::mutex mutex_;
  std::condition_variable not_empty_;
  std::condition_variable not_full_;
  std::deque<CapturedFrame> frames_;
  std::uint64_t dropped_ = 0;
  bool closed_ = false;
};

}  // namespace radcal::camera_capture
