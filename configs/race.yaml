# Main job: take off, race through the seven gates of the UZH track on a minimum-snap trajectory planned by our
# polynomial reference and scaled in time to peak near 60 km/h within the thrust limits, land.
# Paths resolve against this folder.
quadrotor: ../hardware/quads/kingfisher.yaml
simulator: common/simulator.yaml
executive:
  rate_hz: 500
pilot:
  takeoff_height: 1.2
  go_to_speed: 2.0
pipeline: common/geometric_pipeline.yaml
mission:
  track: tracks/race_uzh_7g.yaml
  reference:
    type: race
    approach: 2.5                 # [m] pre/post points before and after each gate centre
    v_max: 16.7                   # [m/s] = 60 km/h
    thrust_margin: 0.85
    yaw_mode: constant
    shrink_evaluations: 600       # greedy per-segment shortening: every segment at its own limit
  hover_before: 1.0
  hover_after: 1.0
