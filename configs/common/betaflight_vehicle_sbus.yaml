# The vehicle process of hover_betaflight.yaml and race_betaflight.yaml (`agi betaflight`,
# executive/processes/betaflight_process.hpp; the flight passes where it stands with --start):
# kingfisher with the genuine Betaflight SITL as its flight controller, SBUS frames in at 100000 baud, the IMU
# Betaflight reads at 1 kHz, motion capture at 400 Hz as UDP datagrams to the host.
quadrotor: ../../hardware/quads/kingfisher.yaml
simulator: simulator_sitl.yaml
sensors:
  seed: 1
  imu: {rate: 1000, latency: 0.0, accelerometer_noise_density: 2.0e-3, accelerometer_random_walk: 3.0e-3,
        gyroscope_noise_density: 1.6968e-4, gyroscope_random_walk: 1.9393e-5}
  mocap: {rate: 400, latency: 0.005, position_std: 0.001, attitude_std: 0.002, dropout: 0.002}
  rotor_speed: {enabled: false}
  battery: {enabled: false}
betaflight:
  settings: ../betaflight/sitl_settings.txt
  fifo_priority: 60             # SCHED_FIFO when allowed (root, or RLIMIT_RTPRIO): its clock follows packet arrival
  loop_fifo_priority: 60
  rc_period: 0.002
input: {type: sbus, receiver_timeout: 0.1}
mocap: {port: 45454}
start: {position: [0.0, 0.0, 0.0], yaw: 0.0}      # --start overrides it
progress_period: 0
