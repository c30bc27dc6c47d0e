# NMPC + INDI (as ekf_nmpc_indi_pipeline.yaml) on estimates from another process: `agi estimator` runs the IMU EKF
# on the sensors the executive publishes and sends its estimates back over iceoryx (executive/ipc_estimator.hpp).
# No estimate for max_age -> the estimator is stale -> the guard coasts max_stale, then the backup pipeline flies.
estimator: {type: ipc, max_age: 0.03, queue_capacity: 4}
sampler: {type: time}
controller:
  type: mpc
  horizon_steps: 20
  step_dt: 0.05
  output: rotor_thrusts
inner_controller: {type: indi, filter_cutoff_hz: 30, filter_damping: 0.7071}
bridge: {type: sim}
