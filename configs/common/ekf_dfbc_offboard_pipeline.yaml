# The pipeline of the paper's offboard configuration (race_offboard.yaml): the estimator and controller of
# ekf_dfbc_sbus_pipeline.yaml (nothing comes back over the radio either), the commands as 43-byte offboard packets
# at 100 Hz into the ground radio's serial port (modules/bridges/offboard_serial_bridge.hpp).
estimator: {type: ekf_model, thrust_input: command, max_pose_age: 0.25, acceleration_noise_density: 2.0}
sampler: {type: time}
# Gains for the radio's delay (some 60 ms from command to body rate, against 22 ms through SBUS): the attitude
# loop's bandwidth k_att / k_rate halved to 6.7 rad/s and the position loop slowed with it, so that the delay
# costs less phase than the SBUS pipeline's gains would (those diverge here: 4.2 m RMSE, a gate missed).
controller:
  type: geometric
  kp: [10, 10, 14]
  kv: [6, 6, 7]
  k_att: [200, 200, 3]
  k_rate: [30, 30, 8]
  drag_compensation: true
  motor_lag_compensation: true
  output: collective_thrust_body_rates
bridge:
  type: offboard
  period: 0.01                  # [s] 100 Hz: a 43-byte packet takes 3.7 ms at 115200 baud
