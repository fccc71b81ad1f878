// Live camera-pose sources: poses another program publishes over LCM, and camera frames turned
// into poses by visual odometry or a fiducial.
//
// Time: every pose leaves on the radar's time base.
//   LCM     poses carry the stamp of their source's own clock, at an unknown offset from the
//           host's. Each is mapped by its arrival (platform::ArrivalClockMapper: the lower
//           envelope of arrival minus stamp), so the calibration's time-offset window only has to
//           cover the residual: the fixed part of the transport's latency.
//   frames  live devices (V4L2, GStreamer) are stamped on host CLOCK_MONOTONIC (the V4L2 driver's
//           buffer stamp, or the host's at the grab); recordings (EuRoC folder, video file) keep
//           the recording's own stamps, which in replay are the time base.
// Live sources drop the oldest pose when the consumer falls behind; a recording of frames is read
// as fast as it is consumed and ends with its last frame.
#pragma once

#include <chrono>
#include <cstddef>
#include <memory>

#include "radcal/camera/camera_model.hpp"
#include "radcal/camera_capture/camera_capture.hpp"
#include "radcal/camera_capture/frame_grabber.hpp"
#include "radcal/core/result.hpp"
#include "radcal/lcm_pose/lcm_bus.hpp"
#include "radcal/lcm_pose/pose_subscriber.hpp"
#include "radcal/platform/arrival_clock_mapper.hpp"
#include "radcal/sources/frame_pose_estimator.hpp"
#include "radcal/sources/queued_source.hpp"

namespace radcal::sources {

struct LcmPoseSourceOptions {
  /// The channel and the validation of its messages; its queue sits before the clock mapping.
  lcm_pose::PoseSubscriberOptions subscriber;
  platform::ArrivalClockMapperOptions clock;
  /// Longest time between two looks at a stop request.
  Duration poll_timeout = std::chrono::milliseconds(50);
  /// Mapped poses held for the consumer (drop-oldest).
  std::size_t capacity = 256;
};

/// Subscribes on `bus` and maps every accepted pose onto host CLOCK_MONOTONIC by its arrival.
/// Rejected messages are counted by reason under the source's errors ("rejected_nan", ...), as
/// are restarts of the clock mapping ("clock_restarts"). Errors: those of PoseSubscriber::Start
/// and invalid clock options (kInvalidArgument).
Result<std::unique_ptr<CameraPoseSource>> OpenLcmPoseSource(std::shared_ptr<lcm_pose::LcmBus> bus,
                                                            LcmPoseSourceOptions options);

struct FramePoseSourceOptions {
  camera_capture::CameraCaptureOptions capture;
  FramePoseOptions poses;
  /// Poses held for the consumer.
  std::size_t capacity = 256;
  /// kDropOldest for live devices, kWaitForRoom for a recording (capture.overflow likewise).
  platform::OverflowPolicy overflow = platform::OverflowPolicy::kDropOldest;
  /// Longest time between two looks at a stop request while no frame comes.
  Duration poll_timeout = std::chrono::milliseconds(100);
};

/// Captures frames from `grabber` on a capture thread and turns them into poses on the source's
/// thread. Frames without a pose are counted by reason under the source's errors. Errors: the
/// estimator's (intrinsics, fiducial options) and the capture options' (kInvalidArgument).
Result<std::unique_ptr<CameraPoseSource>> OpenFramePoseSource(
    std::unique_ptr<camera_capture::FrameGrabber> grabber, const camera::CameraModel& camera,
    FramePoseSourceOptions options);

}  // namespace radcal::sources
