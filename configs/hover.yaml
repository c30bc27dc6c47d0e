# Take off, hover for five seconds, land.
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
  reference: {type: hover, position: [0.0, 0.0, 1.5], yaw: 0.0, duration: 5.0}
  hover_before: 0.5
  hover_after: 0.5
