# `agi camera` and `agi perception` on the UZH race track: 640 x 480 float depth at 30 Hz (issue 6, item 5).
# Both processes (and the executive's DetectionMonitor) read this one file, so the camera that renders and the
# detector that reads agree on size, intrinsics, mount and gates.
#   build/bin/agi roudi &                                   # the iceoryx daemon
#   build/bin/agi camera configs/perception/race_640.yaml &  # frames from the executive's telemetry
#   build/bin/agi perception configs/perception/race_640.yaml
track: ../tracks/race_uzh_7g.yaml
encoding: depth32f        # float metres of camera z; +inf where no gate
rate_hz: 30
pose_timeout_s: 0.2       # no frame while the newest telemetry is older than this [s]
gate_bar: 0.3             # [m] the frame's bars around each 2.4 m opening: 3.0 m outside
camera:
  width: 640
  height: 480
  fx: 320.0               # 90 deg horizontal field of view
  fy: 320.0
  mount:
    position: [0.10, 0.0, 0.0]
    pitch_up_deg: 0.0
renderer:
  depth_noise_std: 0.005        # [m] stereo-like depth noise: 5 mm + 0.002 Z^2
  depth_noise_quadratic: 0.002
  seed: 1
detector:
  gate_inner: 2.4               # the track's rectangles; other shapes are scored against their own frames
  gate_outer: 3.0
monitor:
  stale_after_s: 0.3            # no DetectionList for this long: perception is dead
