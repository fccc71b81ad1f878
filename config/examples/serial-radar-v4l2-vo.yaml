# radcald: one TI mmWave radar on its USB serial data port and one V4L2 camera whose egomotion
# comes from monocular visual odometry (a handheld rig, a robot). Visual odometry has no metric
# scale: it is estimated with the extrinsic, one per odometry segment. Every key not given here
# keeps its default (config/radcald.yaml lists them all).

daemon:
  log_level: info

camera:
  # Frames from a live camera, turned into poses by monocular visual odometry.
  source: v4l2
  mode: vo
  # Visual odometry is not metric: the scale is estimated.
  metric: false
  # OpenCV calibration YAML (or a Kalibr camchain with kalibr_camera) of this camera.
  intrinsics: /etc/radcald/camera-intrinsics.yaml
  v4l2:
    # A udev by-id symlink keeps its name when the camera is replugged.
    device: /dev/v4l/by-id/usb-Camera_HD_USB_Camera-video-index0

radars:
  - name: front
    source: serial
    serial:
      # The radar's data port (XDS110: the second of its two ports), out-of-box demo framing.
      device: /dev/serial/by-id/usb-Texas_Instruments_XDS110-if03-port0
      baud_rate: 921600
      framing: out-of-box-demo
      # Stamp frames from the radar's own cycle counter rather than their arrival.
      refine_stamps: true
    initial:
      # The mounting measured at the bench (a result.json of `radcal calibrate`).
      file: /etc/radcald/front-initial.json

queues:
  # Visual odometry wants the freshest frames; a short queue drops the stale ones.
  camera_frames: 4
