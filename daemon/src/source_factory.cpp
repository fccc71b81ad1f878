#include "radcal/daemon/source_factory.hpp"

#include <cstdio>
#include <string>
#include <utility>

#include "radcal/camera/load_camera_model.hpp"
#include "radcal/camera_capture/euroc_folder_grabber.hpp"
#include "radcal/camera_capture/video_capture_grabber.hpp"
#include "radcal/can/socketcan_transport.hpp"
#include "radcal/daemon/runtime_options.hpp"
#include "radcal/lcm_pose/lcm_bus.hpp"
#include "radcal/sources/live_pose_sources.hpp"
#include "radcal/sources/live_radar_sources.hpp"
#include "radcal/sources/recorded_sources.hpp"

namespace radcal::daemon {

namespace {

Error Named(const std::string& who, const Error& error) {
  return Error{error.code, who + ": " + error.message};
}

std::string Hex(std::uint32_t value) {
  char text[16];
  std::snprintf(text, sizeof(text), "0x%03X", value);
  return text;
}

Result<std::unique_ptr<sources::RadarSource>> OpenSerialRadar(const DaemonConfig& config,
                                                              const RadarConfig& radar) {
  sources::SerialRadarSourceOptions options;
  options.serial.device_path = radar.serial.device;
  options.serial.port.baud_rate = radar.serial.baud_rate;
  options.serial.port.exclusive = radar.serial.exclusive;
  options.decoder.framing = radar.serial.framing == SerialFraming::kOutOfBoxDemo
                                ? ti_mmwave::UartFraming::kOutOfBoxDemo
                                : ti_mmwave::UartFraming::kPeopleCounting;
  options.decoder.refine_stamps = radar.serial.refine_stamps;
  options.decoder.baud_rate = radar.serial.baud_rate;
  options.capacity = config.queues.radar_frames;
  return sources::OpenSerialRadarSource(std::move(options));
}

Result<std::unique_ptr<sources::RadarSource>> OpenCanRadar(const DaemonConfig& config,
                                                           const RadarConfig& radar) {
  sources::CanRadarSourceOptions options;
  options.ti_can.mode =
      radar.can.mode == CanMode::kFd ? can::TiCanMode::kFd : can::TiCanMode::kClassic;
  options.ti_can.sensor_offset = radar.can.sensor_offset;
  options.description = "can " + radar.can.interface + " (" + can::ToString(options.ti_can.mode) +
                        ", sensor offset " + Hex(radar.can.sensor_offset) + ")";
  can::SocketCanOptions socket;
  socket.interface = radar.can.interface;
  socket.fd_frames = options.ti_can.mode == can::TiCanMode::kFd;
  // The kernel passes this radar's identifiers only: radars sharing the bus each have a socket.
  socket.filters = options.ti_can.Filters(/*all_sensors=*/false);
  options.open_transport = [socket]() -> Result<std::unique_ptr<can::CanTransport>> {
    Result<std::unique_ptr<can::SocketCanTransport>> opened = can::SocketCanTransport::Open(socket);
    if (!opened.ok()) return opened.error();
    return std::unique_ptr<can::CanTransport>(std::move(*opened));
  };
  options.realtime_stamps = true;  // SO_TIMESTAMPNS stamps on CLOCK_REALTIME
  options.capacity = config.queues.radar_frames;
  return sources::OpenCanRadarSource(std::move(options));
}

Result<std::unique_ptr<camera_capture::FrameGrabber>> MakeGrabber(const CameraSection& camera) {
  if (camera.source == CameraSource::kEuroc) {
    return std::unique_ptr<camera_capture::FrameGrabber>(
        std::make_unique<camera_capture::EurocFolderGrabber>(camera.euroc.folder));
  }
  camera_capture::VideoCaptureGrabberOptions options;
  switch (camera.source) {
    case CameraSource::kVideoFile:
      options.kind = camera_capture::VideoSourceKind::kVideoFile;
      options.target = camera.video_file.path;
      options.file_start = camera.video_file.start;
      break;
    case CameraSource::kV4l2:
      options.kind = camera_capture::VideoSourceKind::kV4l2Device;
      options.target = camera.v4l2.device;
      break;
    case CameraSource::kGStreamer:
      options.kind = camera_capture::VideoSourceKind::kGStreamer;
      options.target = camera.gstreamer.pipeline;
      options.pipeline_end_is_loss = camera.gstreamer.end_is_loss;
      break;
    default:
      return Error{ErrorCode::kInvalidArgument,
                   std::string("camera source ") + ToString(camera.source) + " has no frames"};
  }
  if (std::string why; !options.IsValid(&why)) return Error{ErrorCode::kInvalidArgument, why};
  return camera_capture::MakeVideoCaptureGrabber(std::move(options));
}

sources::FramePoseOptions FramePoseOptionsOf(const CameraSection& camera) {
  sources::FramePoseOptions options;
  switch (camera.mode) {
    case CameraPoseMode::kVo:
      options.mode = sources::FramePoseMode::kVo;
      break;
    case CameraPoseMode::kChessboard:
      options.mode = sources::FramePoseMode::kChessboard;
      options.chessboard.inner_corners_x = camera.chessboard.inner_corners_x;
      options.chessboard.inner_corners_y = camera.chessboard.inner_corners_y;
      options.chessboard.square_size_m = camera.chessboard.square_size_m;
      break;
    case CameraPoseMode::kAprilTag:
      options.mode = sources::FramePoseMode::kAprilTag;
      options.apriltag.family = camera.apriltag.family;
      options.apriltag.layout =
          fiducial::AprilTagLayout::SingleTag(camera.apriltag.tag_id, camera.apriltag.tag_size_m);
      break;
  }
  return options;
}

Result<std::unique_ptr<sources::CameraPoseSource>> OpenFrameCamera(const DaemonConfig& config) {
  const CameraSection& camera = config.camera;
  Result<camera::CameraModel> model =
      camera::LoadCameraModel(camera.intrinsics, camera.kalibr_camera);
  if (!model.ok()) return Named("intrinsics " + camera.intrinsics, model.error());
  Result<std::unique_ptr<camera_capture::FrameGrabber>> grabber = MakeGrabber(camera);
  if (!grabber.ok()) return grabber.error();
  // A wrong device, folder or file is a configuration error, said at start-up; the capture then
  // opens the source itself and reopens it with back-off whenever it is lost.
  if (Status opened = (*grabber)->Open(); !opened.ok()) {
    return Named((*grabber)->Describe(), opened.error());
  }
  (*grabber)->Close();
  const bool live =
      camera.source == CameraSource::kV4l2 || camera.source == CameraSource::kGStreamer;
  sources::FramePoseSourceOptions options;
  options.capture.queue_capacity = config.queues.camera_frames;
  options.capture.gray = true;
  options.capture.overflow = live ? camera_capture::OverflowPolicy::kDropOldest
                                  : camera_capture::OverflowPolicy::kWaitForRoom;
  options.overflow =
      live ? platform::OverflowPolicy::kDropOldest : platform::OverflowPolicy::kWaitForRoom;
  options.capacity = config.queues.camera_poses;
  options.poses = FramePoseOptionsOf(camera);
  return sources::OpenFramePoseSource(std::move(*grabber), *model, std::move(options));
}

Result<std::unique_ptr<sources::CameraPoseSource>> OpenLcmCamera(const DaemonConfig& config) {
  const LcmInput& lcm = config.camera.lcm;
  Result<std::shared_ptr<lcm_pose::LcmBus>> bus = lcm_pose::LcmBus::Open(lcm.url);
  if (!bus.ok()) return Named("lcm " + lcm.url, bus.error());
  sources::LcmPoseSourceOptions options;
  options.subscriber.channel = lcm.channel;
  options.subscriber.validation.expected_world_frame = lcm.world_frame;
  options.subscriber.validation.expected_body_frame = lcm.body_frame;
  options.subscriber.validation.accept_non_metric = !config.camera.metric;
  options.subscriber.queue_capacity = config.queues.camera_poses;
  options.capacity = config.queues.camera_poses;
  return sources::OpenLcmPoseSource(std::move(*bus), std::move(options));
}

}  // namespace

Result<std::unique_ptr<sources::RadarSource>> OpenRadarSource(const DaemonConfig& config,
                                                              const RadarConfig& radar) {
  Result<std::unique_ptr<sources::RadarSource>> source = Error{ErrorCode::kInvalidArgument, ""};
  switch (radar.source) {
    case RadarSource::kReplay:
      source = sources::OpenRadarLogSource(radar.replay.file, RadarLogOptionsOf(radar),
                                           config.queues.radar_frames);
      break;
    case RadarSource::kSerial:
      source = OpenSerialRadar(config, radar);
      break;
    case RadarSource::kCan:
      source = OpenCanRadar(config, radar);
      break;
  }
  if (!source.ok()) return Named("radar " + radar.name, source.error());
  return source;
}

Result<std::unique_ptr<sources::CameraPoseSource>> OpenCameraPoseSource(
    const DaemonConfig& config) {
  Result<std::unique_ptr<sources::CameraPoseSource>> source =
      Error{ErrorCode::kInvalidArgument, ""};
  if (config.camera.source == CameraSource::kTum) {
    source = sources::OpenTumPoseSource(config.camera.tum.file, config.queues.camera_poses);
  } else if (config.camera.source == CameraSource::kLcm) {
    source = OpenLcmCamera(config);
  } else {
    source = OpenFrameCamera(config);
  }
  if (!source.ok()) return Named("camera", source.error());
  return source;
}

}  // namespace radcal::daemon
