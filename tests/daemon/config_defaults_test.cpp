// The configuration's defaults against the defaults of the options they feed.
//
// DaemonConfig keeps its own plain fields (its header includes no driver), so a default that a
// library changes would silently part ways with the daemon's. These tests hold each default of the
// configuration to the library's, except where the daemon means to differ (a replay runs at the
// recorded pace; the stage-0 Doppler noise is measured unless a radar's noise is given).
#include <gtest/gtest.h>

#include "radcal/calib/batch_calibration_options.hpp"
#include "radcal/calib/calibration_pipeline.hpp"
#include "radcal/calib/motion_excitation.hpp"
#include "radcal/camera_capture/camera_capture.hpp"
#include "radcal/camera_capture/video_capture_grabber.hpp"
#include "radcal/can/socketcan_transport.hpp"
#include "radcal/can/ti_can_options.hpp"
#include "radcal/daemon/daemon_config.hpp"
#include "radcal/fiducial/apriltag_pose_estimator.hpp"
#include "radcal/fiducial/chessboard_pose_estimator.hpp"
#include "radcal/lcm_pose/pose_subscriber.hpp"
#include "radcal/online/excitation_monitor.hpp"
#include "radcal/radar/ego_velocity_options.hpp"
#include "radcal/replay/radar_log.hpp"
#include "radcal/serial/serial_port.hpp"
#include "radcal/ti_mmwave/uart_frame_decoder.hpp"

namespace radcal::daemon {
namespace {

TEST(DaemonConfigDefaultsTest, RadarDefaultsAreTheDriversAndTheEstimators) {
  const RadarConfig radar;
  const serial::SerialPortOptions port;
  EXPECT_EQ(radar.serial.baud_rate, port.baud_rate);
  EXPECT_EQ(radar.serial.exclusive, port.exclusive);
  const ti_mmwave::UartDecoderOptions uart;
  EXPECT_EQ(radar.serial.framing == SerialFraming::kPeopleCounting,
            uart.framing == ti_mmwave::UartFraming::kPeopleCounting);
  EXPECT_EQ(radar.serial.refine_stamps, uart.refine_stamps);

  const can::TiCanOptions scheme;
  EXPECT_EQ(radar.can.mode == CanMode::kClassic, scheme.mode == can::TiCanMode::kClassic);
  EXPECT_EQ(radar.can.sensor_offset, scheme.sensor_offset);
  EXPECT_EQ(radar.can.interface, can::SocketCanOptions{}.interface);

  const replay::RadarLogOptions log;
  EXPECT_EQ(log.format, replay::RadarLogFormat::kAuto);
  EXPECT_EQ(radar.replay.format, ReplayFormat::kAuto);
  EXPECT_EQ(radar.replay.speed, log.speed);
  EXPECT_EQ(radar.replay.topic, log.rosbag_topic);

  const radar::EgoVelocityOptions ego;
  EXPECT_EQ(radar.ego_velocity.min_range_m, ego.min_range_m);
  EXPECT_EQ(radar.ego_velocity.max_range_m, ego.max_range_m);
  EXPECT_EQ(radar.ego_velocity.min_snr_db, ego.min_snr_db);
  EXPECT_STREQ(ToString(radar.ego_velocity.model), radar::ToString(ego.model));
  EXPECT_EQ(radar.ego_velocity.fit == EgoVelocityFit::kOrthogonalDistance,
            ego.fit == radar::EgoVelocityFit::kOrthogonalDistance);
  EXPECT_EQ(radar.ego_velocity.doppler_ambiguity_mps, ego.doppler_ambiguity_mps);
  EXPECT_EQ(radar.ego_velocity.min_inliers, ego.min_inliers);
  EXPECT_EQ(radar.ego_velocity.min_inlier_ratio, ego.min_inlier_ratio);
  // No given noise: measured in every window, as calib::Calibrate does by default.
  EXPECT_FALSE(radar.ego_velocity.doppler_sigma_mps);
  EXPECT_TRUE(calib::CalibrationOptions{}.estimate_doppler_noise);
}

TEST(DaemonConfigDefaultsTest, CameraDefaultsAreTheCapturesAndTheEstimators) {
  const CameraSection camera;
  EXPECT_EQ(camera.gstreamer.end_is_loss,
            camera_capture::VideoCaptureGrabberOptions{}.pipeline_end_is_loss);
  const fiducial::ChessboardOptions board;
  EXPECT_EQ(camera.chessboard.inner_corners_x, board.inner_corners_x);
  EXPECT_EQ(camera.chessboard.inner_corners_y, board.inner_corners_y);
  EXPECT_EQ(camera.chessboard.square_size_m, board.square_size_m);
  EXPECT_EQ(camera.apriltag.family, fiducial::AprilTagOptions{}.family);
  EXPECT_EQ(camera.lcm.channel, lcm_pose::PoseSubscriberOptions{}.channel);
  const lcm_pose::PoseValidatorOptions validation;
  EXPECT_EQ(camera.lcm.world_frame, validation.expected_world_frame);
  EXPECT_EQ(camera.lcm.body_frame, validation.expected_body_frame);

  const QueueSection queues;
  EXPECT_EQ(queues.camera_frames, camera_capture::CameraCaptureOptions{}.queue_capacity);
  EXPECT_EQ(queues.camera_poses, lcm_pose::PoseSubscriberOptions{}.queue_capacity);
}

TEST(DaemonConfigDefaultsTest, CalibrationDefaultsAreTheBatchProblems) {
  const DaemonConfig config;
  const calib::BatchCalibrationOptions batch;
  EXPECT_EQ(config.window.knot_spacing, batch.knot_spacing);
  EXPECT_EQ(config.recalibration.time_offset_window_s, batch.time_offset_window_s);
  EXPECT_EQ(config.recalibration.residual == RadarResidual::kDoppler,
            batch.radar_residual == calib::RadarResidualKind::kDoppler);
  EXPECT_EQ(config.recalibration.max_iterations, batch.max_iterations);
  EXPECT_EQ(config.recalibration.threads, batch.num_threads);
  EXPECT_EQ(config.recalibration.static_scene_check, calib::StaticSceneOptions{}.enabled);
  EXPECT_EQ(config.camera.metric, batch.metric);

  const calib::MotionExcitationOptions motion;
  EXPECT_EQ(config.monitor.min_second_axis_rate_radps, motion.min_second_axis_rate_radps);
  EXPECT_EQ(config.monitor.min_direction_spread, motion.min_direction_spread);
  EXPECT_EQ(config.monitor.min_relative_speed, motion.min_relative_speed);
}

TEST(DaemonConfigDefaultsTest, MonitorDefaultsAreTheExcitationMonitors) {
  const DaemonConfig config;
  const online::ExcitationMonitorOptions monitor;
  EXPECT_EQ(config.monitor.min_rms_acceleration_mps2, monitor.min_rms_acceleration_mps2);
  EXPECT_EQ(config.monitor.acceleration_lag, monitor.acceleration_lag);
  EXPECT_EQ(config.monitor.min_rms_speed_mps, monitor.min_rms_speed_mps);
  EXPECT_EQ(config.monitor.min_span, monitor.min_span);
  EXPECT_EQ(config.monitor.min_moving_time, monitor.min_moving_time);
}

}  // namespace
}  // namespace radcal::daemon
