# Pipeline on the simulator's true state: feedthrough estimator, time-based sampler, geometric controller.
estimator: {type: feedthrough}
sampler: {type: time}
controller:
  type: geometric
  kp: [10, 10, 10]
  kv: [6, 6, 6]
  k_att: [150, 150, 3]
  k_rate: [20, 20, 8]
  drag_compensation: true
  motor_lag_compensation: true
  output: rotor_thrusts
bridge: {type: sim}
