#include "radcal/sources/live_pose_sources.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <string>
#include <utility>

namespace radcal::sources {

namespace {

/// "stamp not increasing" -> "rejected_stamp_not_increasing": counter names without blanks.
std::string RejectionCounter(lcm_pose::RejectReason reason) {
  std::string name = std::string("rejected_") + lcm_pose::ToString(reason);
  std::replace(name.begin(), name.end(), ' ', '_');
  std::replace(name.begin(), name.end(), '-', '_');
  return name;
}

void PublishLcmCounters(const lcm_pose::PoseSubscriberStats& stats,
                        const platform::ArrivalClockMapper& mapper, Emitter<StampedPose>& emitter) {
  for (std::size_t i = 0; i < lcm_pose::kRejectReasonCount; ++i) {
    const auto reason = static_cast<lcm_pose::RejectReason>(i);
    emitter.SetErrorCount(RejectionCounter(reason), stats.rejected_count(reason));
  }
  emitter.SetErrorCount("subscriber_dropped", stats.dropped);
  emitter.SetErrorCount("clock_restarts", mapper.restarts());
  emitter.SetErrorCount("late_poses", mapper.late_samples());
}

void PublishCaptureCounters(const camera_capture::CameraCaptureStats& stats,
                            Emitter<StampedPose>& emitter) {
  emitter.SetErrorCount("dropped_frames", stats.dropped);
  emitter.SetErrorCount("late_frames", stats.late);
  emitter.SetErrorCount("corrupt_frames", stats.corrupt);
  emitter.SetErrorCount("missing_frames", stats.missing);
  emitter.SetErrorCount("malformed_entries", stats.malformed);
  emitter.SetErrorCount("disconnects", stats.disconnects);
  emitter.SetErrorCount("open_failures", stats.open_failures);
  emitter.SetErrorCount("stalls", stats.stalls);
}

}  // namespace

Result<std::unique_ptr<CameraPoseSource>> OpenLcmPoseSource(std::shared_ptr<lcm_pose::LcmBus> bus,
                                                            LcmPoseSourceOptions options) {
  const std::string description = "lcm " +
                                  (bus->url().empty() ? std::string("(default url)") : bus->url()) +
                                  " channel " + options.subscriber.channel;
  if (std::string why; !options.clock.IsValid(&why)) {
    return Error{ErrorCode::kInvalidArgument, description + ": clock mapping: " + why};
  }
  if (options.poll_timeout <= Duration::zero() || options.capacity == 0) {
    return Error{ErrorCode::kInvalidArgument,
                 description + ": poll_timeout must be > 0 and capacity >= 1"};
  }
  Result<std::unique_ptr<lcm_pose::PoseSubscriber>> started =
      lcm_pose::PoseSubscriber::Start(std::move(bus), options.subscriber);
  if (!started.ok())
    return Error{started.error().code, description + ": " + started.error().message};
  std::shared_ptr<lcm_pose::PoseSubscriber> subscriber = std::move(*started);
  return CameraPoseSource::Start(
      description, options.capacity, platform::OverflowPolicy::kDropOldest,
      [subscriber, options](Emitter<StampedPose>& emitter) -> std::string {
        platform::ArrivalClockMapper mapper(options.clock);
        lcm_pose::ReceivedPose received;
        while (!emitter.stop_requested()) {
          switch (subscriber->Next(options.poll_timeout, &received)) {
            case lcm_pose::NextResult::kPose: {
              StampedPose pose = std::move(received.pose);
              pose.stamp = mapper.Map(pose.stamp, received.received);
              emitter.Emit(std::move(pose));
              break;
            }
            case lcm_pose::NextResult::kTimeout:
              break;
            case lcm_pose::NextResult::kEnded:
              PublishLcmCounters(subscriber->stats(), mapper, emitter);
              return "lcm dispatch ended";
            case lcm_pose::NextResult::kStopped:
              return "stopped";
          }
          PublishLcmCounters(subscriber->stats(), mapper, emitter);
        }
        subscriber->RequestStop();
        return "stopped";
      });
}

Result<std::unique_ptr<CameraPoseSource>> OpenFramePoseSource(
    std::unique_ptr<camera_capture::FrameGrabber> grabber, const camera::CameraModel& camera,
    FramePoseSourceOptions options) {
  const std::string description = grabber->Describe() + " through " + ToString(options.poses.mode);
  Result<std::unique_ptr<FramePoseEstimator>> estimator =
      FramePoseEstimator::Create(camera, options.poses);
  if (!estimator.ok()) {
    return Error{estimator.error().code, description + ": " + estimator.error().message};
  }
  if (options.poll_timeout <= Duration::zero() || options.capacity == 0) {
    return Error{ErrorCode::kInvalidArgument,
                 description + ": poll_timeout must be > 0 and capacity >= 1"};
  }
  Result<std::unique_ptr<camera_capture::CameraCapture>> started =
      camera_capture::CameraCapture::Start(std::move(grabber), options.capture);
  if (!started.ok())
    return Error{started.error().code, description + ": " + started.error().message};
  std::shared_ptr<camera_capture::CameraCapture> capture = std::move(*started);
  std::shared_ptr<FramePoseEstimator> poses = std::move(*estimator);
  const Duration poll_timeout = options.poll_timeout;
  return CameraPoseSource::Start(
      description, options.capacity, options.overflow,
      [capture, poses, poll_timeout](Emitter<StampedPose>& emitter) -> std::string {
        camera_capture::CapturedFrame frame;
        while (!emitter.stop_requested()) {
          const camera_capture::NextResult next = capture->Next(poll_timeout, &frame);
          PublishCaptureCounters(capture->stats(), emitter);
          switch (next) {
            case camera_capture::NextResult::kFrame:
              break;
            case camera_capture::NextResult::kStalled:
              continue;
            case camera_capture::NextResult::kEndOfStream:
              return "end of stream";
            case camera_capture::NextResult::kStopped:
              return "stopped";
          }
          FrameOutcome outcome = poses->Process(frame.image, frame.stamp);
          if (outcome.pose) {
            if (!emitter.Emit(std::move(*outcome.pose))) break;
            continue;
          }
          // "lost_tracking: too few features" counts as lost_tracking.
          emitter.CountError("no_pose_" + outcome.reason.substr(0, outcome.reason.find(':')));
        }
        capture->RequestStop();
        return "stopped";
      });
}

}  // namespace radcal::sources
