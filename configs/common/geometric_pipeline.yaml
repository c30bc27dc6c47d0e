# Pipeline on the simulator's true state: feedthrough estimator, time-based sampler, geometric controller.
estimator: {type: feedthrough}
sampler: {type: time}
# Gains: Sun et al. (T-RO 2022) use kp 10, kv 6, k_att 150, k_rate 20 (the controller's defaults). Against our
# simulator's 33 ms motor lag a stiffer position loop and a faster attitude loop (k_att / k_rate = 13 1/s instead of
# 7.5) cut the race RMSE by ~3x; they were chosen on race.yaml, circle.yaml and hover.yaml with a margin from the
# unstable edge (k_att / k_rate = 22 1/s oscillates at hover) and only then flown on the external race_togt.yaml.
controller:
  type: geometric
  kp: [20, 20, 20]
  kv: [9, 9, 9]
  k_att: [400, 400, 3]
  k_rate: [30, 30, 8]
  drag_compensation: true
  motor_lag_compensation: true
  output: rotor_thrusts
bridge: {type: sim}
