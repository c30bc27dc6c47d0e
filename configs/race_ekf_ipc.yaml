# race_ekf_bem.yaml with the EKF in another process (issue 6): `agi fly configs/race_ekf_ipc.yaml` starts the
# iceoryx daemon (`agi roudi`, unless one runs) and `agi estimator configs/estimators/ekf_imu.yaml`, publishes the
# simulated IMU and motion capture every tick, and flies NMPC + INDI on the estimates that come back. If the
# estimator process dies (try `pkill -9 -f "agi estimator"` mid-flight), its estimates go stale within max_age
# (30 ms), the guard trips after max_stale and the backup pipeline (the same EKF in-process, geometric
# controller) holds hover; the estimator is restarted after 0.5 s and the primary flies again once its estimates
# have been fresh for 1 s. `agi camera` renders the gates from the telemetry's pose (640x480 depth, 30 Hz) and
# `agi perception` detects them in the frames, zero-copy; the flight scores the detections against the truth.
# Real time only. Compare: agi fly configs/race_ekf_bem.yaml --realtime.
# Paths resolve against this folder.
quadrotor: ../hardware/quads/kingfisher.yaml
simulator: common/simulator_bem.yaml
sensors: common/sensors.yaml
executive:
  rate_hz: 500
  realtime: true
pilot:
  takeoff_height: 1.2
  go_to_speed: 2.0
pipeline: common/ipc_nmpc_indi_pipeline.yaml
backup_pipeline: common/ekf_dfbc_pipeline.yaml
guard:
  watch: primary
  box: {min: [-15.0, -15.0, -0.5], max: [15.0, 15.0, 10.0]}   # [m] world: the track with room to spare
  max_stale: 0.02                                            # [s] coasting on the last command before the switch
ipc:
  roudi: spawn
  roudi_config: iceoryx/roudi.toml
  processes:
    - {name: estimator, args: [estimator, estimators/ekf_imu.yaml, --quiet], restart_after: 0.5}
    - {name: camera, args: [camera, perception/race_640.yaml], restart_after: 0.5}
    - {name: perception, args: [perception, perception/race_640.yaml], restart_after: 0.5}
  perception: perception/race_640.yaml          # detections against the truth: <out>/detections.csv
  return_to_primary_after: 1.0
mission:
  track: tracks/race_uzh_7g.yaml
  reference:
    type: race
    approach: 2.5
    v_max: 16.7
    thrust_margin: 0.85
    yaw_mode: constant
    shrink_evaluations: 600
  hover_before: 1.0
  hover_after: 3.0
  timeout: 90.0
