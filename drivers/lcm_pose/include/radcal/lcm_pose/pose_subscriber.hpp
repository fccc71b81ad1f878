// PoseSubscriber: live external egomotion, radcal.pose_t messages on an LCM channel turned into
// validated radcal::StampedPose values.
//
// Threading. The subscriber owns a thread that dispatches the bus: it polls LCM's file descriptor
// next to a StopSignal and calls lcm_handle_timeout(0) when a message is waiting. It does not
// leave the dispatching to an explicit Poll() by the consumer, because the consumer (the daemon's
// calibration) is busy for seconds at a time in a solve, and LCM does not wait: a subscription
// holds at most 30 undelivered messages and drops the rest without telling anyone (a 100 Hz SLAM
// fills that in 0.3 s), and udpm's receive buffers overflow and lose datagrams just as quietly. The
// thread takes every message off LCM at once, so every loss happens in radcal's own bounded queue,
// where it is counted, and stamps are judged in arrival order whatever the consumer does. It is
// also the shape of CameraCapture, so the daemon reads camera frames and external poses alike
// with Next(timeout). Stopping is immediate: RequestStop() raises the StopSignal, which ends the
// poll at once, and the destructor joins the thread and unsubscribes.
//
// Each message on the channel is decoded (DecodePoseMessage) and checked (PoseValidator). Accepted
// poses go to `on_pose` when it is set (called on the subscriber thread: keep it short), else to a
// bounded queue that drops the oldest pose when full (the freshest poses are the ones a live
// calibration still needs; the gap is counted). Rejected messages are counted by reason and
// logged through spdlog, rate-limited per reason: every one of the first `log_first_n_rejections`,
// then every `log_every_nth_rejection`-th, each line with the running count. Nothing throws.
//
// Counters (stats(), any thread): received = accepted + the sum of rejected; with the queue,
// accepted = delivered + dropped + poses still queued; with on_pose, delivered = accepted.
// If LCM's dispatch fails (lcm_handle < 0: a network error, the end of a file:// log), the thread
// ends; Next() returns the poses still queued and then kEnded.
#pragma once

#include <lcm/lcm.h>

#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "radcal/core/result.hpp"
#include "radcal/core/stamped_pose.hpp"
#include "radcal/core/time.hpp"
#include "radcal/lcm_pose/lcm_bus.hpp"
#include "radcal/lcm_pose/pose_validator.hpp"
#include "radcal/platform/stop_signal.hpp"

namespace radcal::lcm_pose {

/// An accepted pose and what came with it.
struct ReceivedPose {
  StampedPose pose;  // on the source's clock (message stamp_ns)
  bool metric = true;
  /// CLOCK_MONOTONIC when the message was dispatched: for latency, and for relating the source's
  /// clock to the host's.
  Timestamp received;
};

struct PoseSubscriberOptions {
  /// LCM channel; LCM treats it as a regular expression matched against the whole channel name.
  std::string channel = "RADCAL_CAMERA_POSE";
  PoseValidatorOptions validation;
  /// Poses held for Next(); >= 1. Unused with on_pose.
  std::size_t queue_capacity = 256;
  /// When set, receives every accepted pose on the subscriber thread instead of the queue.
  std::function<void(const ReceivedPose&)> on_pose;
  /// Rejection logging: every one of the first n of each reason, then every nth-th; both >= 1.
  std::uint64_t log_first_n_rejections = 10;
  std::uint64_t log_every_nth_rejection = 100;

  /// False, with every violated condition in *error (if not null).
  bool IsValid(std::string* error) const;
};

struct PoseSubscriberStats {
  std::uint64_t received = 0;   // messages dispatched on the channel
  std::uint64_t accepted = 0;   // passed decoding and validation
  std::uint64_t delivered = 0;  // handed to on_pose or returned by Next()
  std::uint64_t dropped = 0;    // pushed out of the full queue
  std::array<std::uint64_t, kRejectReasonCount> rejected{};  // indexed by RejectReason
  bool ended = false;  // LCM's dispatch failed; nothing more will arrive

  std::uint64_t rejected_count(RejectReason reason) const {
    return rejected[static_cast<std::size_t>(reason)];
  }
  std::uint64_t rejected_total() const;
};

enum class NextResult {
  kPose,     // *pose holds the oldest queued pose
  kTimeout,  // none arrived within the timeout
  kEnded,    // LCM's dispatch failed and the queue is drained
  kStopped,  // RequestStop() was called
};

const char* ToString(NextResult result);

class PoseSubscriber {
 public:
  /// Validates the options, subscribes and starts the thread.
  /// Errors: kInvalidArgument (options, with every reason); kFailedPrecondition when the bus
  /// already has a handler; kIoError when LCM refuses the subscription or the stop signal fails.
  static Result<std::unique_ptr<PoseSubscriber>> Start(std::shared_ptr<LcmBus> bus,
                                                       PoseSubscriberOptions options);

  PoseSubscriber(const PoseSubscriber&) = delete;
  PoseSubscriber& operator=(const PoseSubscriber&) = delete;
  /// Stops, joins the thread, unsubscribes and releases the bus.
  ~PoseSubscriber();

  /// Waits up to `timeout` (>= 0) for the next pose. Only without on_pose (asserted); one
  /// consumer thread.
  NextResult Next(Duration timeout, ReceivedPose* pose);

  /// Ends dispatching; Next() returns kStopped from now on. Thread-safe.
  void RequestStop();

  PoseSubscriberStats stats() const;
  const PoseSubscriberOptions& options() const { return options_; }

 private:
  PoseSubscriber(std::shared_ptr<LcmBus> bus, PoseSubscriberOptions options,
                 platform::StopSignal stop);

  static void OnLcmMessage(const lcm_recv_buf_t* rbuf, const char* channel, void* self);
  void HandleMessage(const void* data, std::size_t size);
  void Reject(RejectReason reason, const std::string& detail);
  void Deliver(ReceivedPose&& pose);
  void Run();

  std::shared_ptr<LcmBus> bus_;
  PoseSubscriberOptions options_;
  platform::StopSignal stop_;
  lcm_subscription_t* subscription_ = nullptr;

  // Subscriber thread only.
  PoseValidator validator_;

  mutable std::mutex mutex_;  // guards the queue, the counters and the flags below
  std::condition_variable not_empty_;
  std::deque<ReceivedPose> queue_;
  PoseSubscriberStats stats_;
  bool stop_requested_ = false;

  std::thread thread_;  // last: started after every member above exists, joined first
};

}  // namespace radcal::lcm_pose
