# The pipeline of ekf_dfbc_pipeline.yaml through the serial bridge: the IMU-driven EKF (fed by the flight
# controller's FEEDBACK and the vehicle's motion-capture datagrams), the geometric controller's four rotor thrusts
# sent as ROTOR_THRUST messages over the serial line (modules/bridges/serial_bridge.hpp).
# Ages before the estimate counts as unusable: 0.25 s rather than the defaults (50 ms IMU, 0.1 s pose), because
# this 2-core VM pauses every process for up to ~0.1 s at times (measured: host and vehicle late together); the
# EKF predicts across such a gap, and a real loss of the line is the link timeout's business.
estimator: {type: ekf_imu, max_imu_age: 0.25, max_pose_age: 0.25}
sampler: {type: time}
controller:
  type: geometric
  kp: [20, 20, 20]
  kv: [9, 9, 9]
  k_att: [400, 400, 3]
  k_rate: [30, 30, 8]
  drag_compensation: true
  motor_lag_compensation: true
  output: rotor_thrusts
bridge:
  type: serial
  command: rotor_thrust
  timesync_rate_hz: 10
