# Circle of radius 4 m at 5 m/s (the paper's VIO experiment), two laps, on the true state.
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
  reference:
    type: circle
    centre: [0.0, 0.0, 1.5]
    radius: 4.0
    speed: 5.0
    laps: 2.0
    ramp_time: 2.0
  hover_before: 1.0
  hover_after: 1.0
