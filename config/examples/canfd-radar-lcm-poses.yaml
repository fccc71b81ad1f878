# radcald: one TI radar on a CAN-FD bus and metric camera poses over LCM from the vehicle's
# localisation (VIO, stereo or GNSS/INS, publishing radcal.pose_t). The poses are metric, so the
# scale is fixed to 1. A car drives on a plane and turns about one axis, which leaves the radar's
# lever arm along that axis unobservable; the CAD mounting serves as the prior that holds it.
# Every key not given here keeps its default (config/radcald.yaml lists them all).

daemon:
  log_level: info

camera:
  source: lcm
  # Metric egomotion: scale fixed to 1, messages with metric == false are refused.
  metric: true
  lcm:
    # UDP multicast on this host only (ttl=0); the publisher uses the same URL.
    url: "udpm://239.255.76.67:7667?ttl=0"
    channel: RADCAL_CAMERA_POSE
    world_frame: map
    body_frame: camera

radars:
  - name: front
    source: can
    can:
      interface: can0
      mode: fd
      # A second radar on can0 would take sensor_offset 0x100, a third 0x200, ...
      sensor_offset: 0x000
    initial:
      # The CAD mounting: radar boresight along the camera's optical axis, radar up = camera -y
      # (R_cr a +90 deg turn about x), radar origin 35 cm below and 10 cm ahead of the camera.
      quaternion_wxyz: [0.7071067811865476, 0.7071067811865476, 0, 0]
      translation_m: [0.0, 0.35, 0.10]
      time_offset_s: 0.0
      # How far the bracket may be from the CAD values: the prior's sigmas.
      prior_sigma:
        rotation_deg: 2
        translation_m: 0.02

recalibration:
  # Vehicle windows are long and mostly straight: widen the time offset search for CAN latency.
  time_offset_window_s: 0.25
