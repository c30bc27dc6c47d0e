# The pipeline of a vehicle flown through Betaflight over SBUS: nothing comes back over the line, so the
# estimator is the model-based EKF on motion capture alone, driven by the commanded collective thrust (its body
# rates carry no torque: the rotation is a random walk the poses correct; modules/estimators/ekf_model.hpp); the
# geometric controller's collective thrust and body rates become SBUS channels (modules/bridges/sbus_bridge.hpp).
estimator: {type: ekf_model, thrust_input: command, max_pose_age: 0.25}
sampler: {type: time}
controller:
  type: geometric
  kp: [20, 20, 20]
  kv: [9, 9, 9]
  k_att: [400, 400, 3]
  k_rate: [30, 30, 8]
  drag_compensation: true
  motor_lag_compensation: true
  output: collective_thrust_body_rates
bridge:
  type: sbus
  frame_period: 0.004           # [s] a frame every 4 ms: the line carries one in 3 ms (100000 baud 8E2)
