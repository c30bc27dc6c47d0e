# A configuration with one bad value (executive.rate_hz below 10 Hz), for the command-line error test.
quadrotor: ../../../hardware/quads/kingfisher.yaml
simulator: ../../../configs/common/simulator.yaml
executive: {rate_hz: 5}
pilot: {}
pipeline: ../../../configs/common/geometric_pipeline.yaml
mission:
  reference: {type: hover, position: [0.0, 0.0, 1.0], duration: 1.0}
