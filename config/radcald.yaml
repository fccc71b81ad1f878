# radcald configuration: every key with its default.
#
# Keys left out keep these defaults, and with no file at all radcald runs with them: one replayed
# radar and camera poses from a TUM file, both paths given on the command line. Check a file with
# `radcald --check-config FILE`. Units are SI; times in seconds. The schema of these keys is
# daemon/src/config_schema.cpp; a test holds this file to it.

# The service itself: where it keeps its state, how it logs, how it talks to systemd.
daemon:
  # Calibration state of every radar, one subfolder per radar name.
  state_dir: /var/lib/radcald
  # Runtime directory; the control socket lives here.
  runtime_dir: /run/radcald
  # Least severity that is logged. One of trace | debug | info | warn | error | critical | off.
  log_level: info
  # Tell systemd READY=1, STATUS= and WATCHDOG=1 when NOTIFY_SOCKET is set (the watchdog interval is
  # systemd's WatchdogSec).
  sd_notify: true
  # Nice value of the calibration worker, so that a solve never starves the readers. Range
  # [-20, 19].
  worker_nice: 10

# The one camera-pose source: ready poses T_wc (tum, lcm), or camera frames (euroc, video-file,
# v4l2, gstreamer) turned into poses by visual odometry or a fiducial (camera.mode). Only the
# subsection of the chosen source is used.
camera:
  # Where the camera egomotion comes from: poses (tum, lcm) or frames (euroc, video-file, v4l2,
  # gstreamer) turned into poses by camera.mode. One of tum | euroc | video-file | v4l2 | gstreamer
  # | lcm.
  source: tum
  # The egomotion is metric (fiducial, stereo, VIO, GNSS): scale fixed to 1; for lcm, false also
  # accepts messages with metric == false.
  metric: false
  # Frame sources: monocular visual odometry (scale unknown) or metric poses from a chessboard or an
  # AprilTag. One of vo | chessboard | apriltag.
  mode: vo
  # OpenCV calibration YAML or Kalibr camchain; required by frame sources.
  intrinsics: ""
  # Camera of a Kalibr camchain.
  kalibr_camera: cam0
  # source tum: poses from a file (replay).
  tum:
    # TUM pose file T_wc ('# segment N' lines mark scale segments); empty: from the command line.
    file: ""
  # source euroc: an EuRoC image folder (replay).
  euroc:
    # EuRoC camera folder (data.csv, data/); empty: from the command line.
    folder: ""
  # source video-file: a recorded video (replay).
  video_file:
    # Video file; frame stamps from its presentation times; empty: from the command line.
    path: ""
    # Stamp of the video's first frame [s]. Range [0, 10000000000].
    start_s: 0
  # source v4l2: a live camera.
  v4l2:
    # V4L2 device node, /dev/v4l/by-id/ symlink or index N; required by source v4l2.
    device: ""
  # source gstreamer: a live GStreamer pipeline.
  gstreamer:
    # GStreamer pipeline ending in an appsink; required by source gstreamer.
    pipeline: ""
    # The end of the pipeline's stream is a lost source (reopened), not the end.
    end_is_loss: true
  # mode chessboard: the board (metric poses in the board frame).
  chessboard:
    # Inner corners along the board's x (one of x and y odd, the other even). Range [3, 1000].
    inner_corners_x: 9
    # Inner corners along the board's y. Range [3, 1000].
    inner_corners_y: 6
    # Edge of one square [m]. Range [0.0001, 100].
    square_size_m: 0.1
  # mode apriltag: one tag (metric poses in the tag frame).
  apriltag:
    # AprilTag family. One of tag36h11 | tag36h10 | tag25h9 | tag16h5 | tagCircle21h7 |
    # tagCircle49h12 | tagCustom48h12 | tagStandard41h12 | tagStandard52h13.
    family: tag36h11
    # Id of the tag whose frame is the world. Range [0, 1000000].
    tag_id: 0
    # Edge of the tag's black square [m]. Range [0.0001, 100].
    tag_size_m: 0.16
  # source lcm: radcal.pose_t messages (msgs/lcm/radcal/pose_t.lcm).
  lcm:
    # LCM provider URL; empty: LCM's default ($LCM_DEFAULT_URL, else UDP multicast).
    url: ""
    # Channel of radcal.pose_t.
    channel: RADCAL_CAMERA_POSE
    # Required world_frame of the messages; empty accepts any.
    world_frame: ""
    # Required body_frame of the messages; empty accepts any.
    body_frame: ""

# The radars, at least one, each with a unique name and its own calibration state. Only the
# subsection of a radar's source is used (can also sets the scheme of a replayed candump log, serial
# the line rate of a replayed UART capture).
radars:
  # Unique name, [a-z0-9_-]+: the state folder, log lines. Required in every radar section.
  - name: radar0
    # TI mmWave over a serial port, TI CAN / CAN-FD on SocketCAN, or a recorded log. One of serial |
    # can | replay. Required in every radar section.
    source: replay
    # source serial: TI mmWave UART.
    serial:
      # Serial device node or udev symlink; required by source serial.
      device: ""
      # Line rate (also of a replayed ti-uart / ti-chunks capture) [bit/s]. Range [1, 4000000].
      baud_rate: 921600
      # Open the port exclusively (TIOCEXCL).
      exclusive: true
      # UART framing: the out-of-box demo (SDK 1.x-3.x) or the 3-D People Counting lab. One of
      # out-of-box-demo | people-counting.
      framing: out-of-box-demo
      # Stamp frames from the radar's timeCpuCycles counter (out-of-box framing only).
      refine_stamps: false
    # source can: the TI CAN / CAN-FD scheme on SocketCAN; several radars may share a bus, each with
    # its own sensor offset.
    can:
      # SocketCAN interface.
      interface: can0
      # CAN FD (64-byte frames) or Classical CAN (also for a replayed candump log). One of fd |
      # classic.
      mode: fd
      # This radar's identifier offset, 0x000..0x700 in steps of 0x100, one per radar on a bus.
      # Range [0x000, 0x700].
      sensor_offset: 0x000
    # source replay: a recorded log.
    replay:
      # Recorded radar log; empty: from the command line.
      file: ""
      # Format of the log; auto: from its bytes. One of auto | csv | ti-uart | ti-chunks | candump |
      # rosbag.
      format: auto
      # Rosbag: the PointCloud2 topic; empty: the bag's only one.
      topic: ""
      # Deliver each frame when its stamp is due, or as fast as the daemon takes them. One of
      # recorded | as-fast-as-possible.
      pace: recorded
      # Playback speed of the recorded pace, 2 = twice as fast. Range (0, 1000].
      speed: 1
    # Per-frame radar ego-velocity (radar::EgoVelocityOptions; the other settings keep the library's
    # defaults).
    ego_velocity:
      # Detections nearer than this are dropped [m]. Range [0, 100000].
      min_range_m: 0.3
      # Detections farther than this are dropped [m]. Range (0, 100000].
      max_range_m: 1000
      # Detections below this SNR are dropped [dB]. Range [-100, 200].
      min_snr_db: 0
      # 3-D or planar velocity; auto: planar when every z is 0. One of auto | spatial | planar.
      model: auto
      # Least squares or orthogonal distance regression on the inliers. One of ls | odr.
      fit: ls
      # Doppler noise of one detection; null: measured in every window [m/s]. Range [0.0001, 10].
      doppler_sigma_mps: null
      # The radar profile's unambiguous velocity v_max; 0: no unwrapping [m/s]. Range [0, 1000].
      doppler_ambiguity_mps: 0
      # Least inliers of a usable frame. Range [4, 100000].
      min_inliers: 15
      # Least inliers / gated detections of a usable frame. Range [0, 1].
      min_inlier_ratio: 0.5
    # The factory / initial calibration: a file with a T_cam_radar object (result.json of radcal
    # calibrate, truth.json, a CAD value) or the same values inline, not both. Empty and null: none.
    initial:
      # Factory / initial calibration: JSON with a T_cam_radar object (result.json, CAD).
      file: ""
      # Inline R_cr instead of the file, [w, x, y, z]; null: not given. Range [-1.001, 1.001].
      quaternion_wxyz: null
      # Inline t_cr (the radar origin in the camera frame); null: not given [m]. Range [-100, 100].
      translation_m: null
      # Inline time offset tau; null: not given [s]. Range [-10, 10].
      time_offset_s: null
      # Sigmas of the initial calibration as a Gaussian prior (thesis eq. 5.59).
      prior_sigma:
        # Use the initial calibration as a prior with this rotation sigma; null: the file's
        # prior_sigma, if any [deg]. Range (0, 180].
        rotation_deg: null
        # Use the initial calibration as a prior with this translation sigma; null: the file's
        # prior_sigma, if any [m]. Range (0, 100].
        translation_m: null

# The sliding window of radar frames and camera poses.
window:
  # Length of the sliding window of radar frames and camera poses [s]. Range [1, 3600].
  length_s: 60
  # Knot spacing of the egomotion spline [s]. Range [0.01, 2].
  knot_spacing_s: 0.1

# The excitation monitor: a calibration runs only on a window whose motion can show the extrinsic.
monitor:
  # How often the excitation monitor judges the window [s]. Range [0.1, 60].
  period_s: 1
  # Least RMS angular rate about the second rotation axis (the lever arm needs two) [rad/s]. Range
  # [0, 10].
  min_second_axis_rate_radps: 0.05
  # Least second eigenvalue of the spread of travel directions (R_cr needs two). Range [0, 0.5].
  min_direction_spread: 0.01
  # Samples slower than this fraction of the RMS speed carry no direction. Range [0, 1].
  min_relative_speed: 0.2
  # Least noise-corrected RMS change of the radar velocity per second (the time offset needs a
  # changing velocity) [m/s^2]. Range [0, 100].
  min_rms_acceleration_mps2: 0.2
  # The lag over which the radar velocity's change is measured [s]. Range [0.05, 10].
  acceleration_lag_s: 0.5
  # Least RMS radar speed (the scale, rotation and time offset need motion) [m/s]. Range [0, 100].
  min_rms_speed_mps: 0.25
  # Least span of data in the window before a calibration [s]. Range [0, 3600].
  min_span_s: 20
  # Least time in the window during which the radar reported motion [s]. Range [0, 3600].
  min_moving_time_s: 10

# When and how calib::Calibrate runs on a snapshot of the window.
recalibration:
  # Least time between two calibrations of a radar; below window.length_s two windows share data,
  # which fusion would count twice [s]. Range [0, 86400].
  cooldown_s: 60
  # The time offset is searched in [-window, window] [s]. Range [0.001, 10].
  time_offset_window_s: 0.25
  # Radar residual: one per detection (doppler) or one per frame (ego-velocity). One of doppler |
  # ego-velocity.
  residual: doppler
  # Drop detections that are no static world point seen again, then solve again.
  static_scene_check: true
  # Solver iterations of the batch problem. Range [1, 1000].
  max_iterations: 50
  # Solver threads of the batch problem. Range [1, 64].
  threads: 1

# The gates a calibration result must pass to be fused.
acceptance:
  # Largest rotation stddev about any camera axis of an accepted result [deg]. Range (0, 180].
  max_rotation_stddev_deg: 0.5
  # Largest translation stddev along any camera axis of an accepted result [m]. Range (0, 10].
  max_translation_stddev_m: 0.02
  # Largest time offset stddev of an accepted result [s]. Range (0, 1].
  max_time_offset_stddev_s: 0.002
  # Least RMS of the whitened radar residual (about 1 when the noise model fits). Range [0, 100].
  min_radar_whitened_rms: 0.5
  # Largest RMS of the whitened radar residual. Range (0, 100].
  max_radar_whitened_rms: 2

# Drift: the fused calibration differs from the active one, significantly and by more than the
# floors, in consecutive windows.
drift:
  # Chi-square significance at which the fused and the active calibration differ. Range (0, 1).
  significance: 0.999
  # Rotation differences below this are never drift [deg]. Range [0, 180].
  min_rotation_deg: 0.5
  # Translation differences below this are never drift [m]. Range [0, 10].
  min_translation_m: 0.02
  # Time offset differences below this are never drift [s]. Range [0, 1].
  min_time_offset_s: 0.005
  # Accepted windows in a row that must show the drift (k). Range [1, 100].
  consecutive_windows: 2
  # On drift: adopt the new calibration, or hold the active one and report. One of adopt | hold.
  policy: adopt

# Capacities of the bounded queues between the threads.
queues:
  # Decoded radar frames queued per radar. Range [1, 1000000].
  radar_frames: 256
  # Camera frames queued before pose estimation (the oldest is dropped when full). Range [1, 1000].
  camera_frames: 4
  # Camera poses queued for the window. Range [1, 1000000].
  camera_poses: 256
