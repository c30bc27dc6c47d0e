# `agi camera` and `agi perception` on the UZH race track at 1920 x 1080: Z16 depth (uint16 mm, 4,147,200 B: a
# float frame, 8.3 MB, does not fit a 4 MiB camera chunk) at 30 Hz.
track: ../tracks/race_uzh_7g.yaml
encoding: depth16
rate_hz: 30
pose_timeout_s: 0.2
gate_bar: 0.3
camera:
  width: 1920
  height: 1080
  fx: 960.0               # 90 deg horizontal field of view
  fy: 960.0
  mount:
    position: [0.10, 0.0, 0.0]
    pitch_up_deg: 0.0
renderer:
  depth_noise_std: 0.005
  depth_noise_quadratic: 0.002
  seed: 1
detector:
  gate_inner: 2.4
  gate_outer: 3.0
monitor:
  stale_after_s: 0.3
