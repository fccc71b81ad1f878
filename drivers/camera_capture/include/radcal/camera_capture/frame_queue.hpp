// FrameQueue: the bounded hand-over between the capture thread and the consumer, the platform's
// BoundedQueue of captured frames (drop-oldest for live cameras, wait-for-room for recordings
// processed offline; see radcal/platform/bounded_queue.hpp).
#pragma once

#include "radcal/camera_capture/captured_frame.hpp"
#include "radcal/platform/bounded_queue.hpp"

namespace radcal::camera_capture {

using platform::OverflowPolicy;
using platform::PopResult;
using platform::PushResult;
using FrameQueue = platform::BoundedQueue<CapturedFrame>;

}  // namespace radcal::camera_capture
