# The vehicle process of race_firmware_serial.yaml (`agi firmware`, executive/processes/firmware_process.hpp): the
# simulated vehicle of configs/vehicle_firmware.yaml (kingfisher, our firmware behind a 1 Mbaud line, the
# paper's sensor suite, mocap at 400 Hz as UDP datagrams), standing at the race track's start.
quadrotor: ../../hardware/quads/kingfisher.yaml
simulator: simulator_firmware.yaml
sensors:
  seed: 1
  imu: {rate: 1000, latency: 0.0005, accelerometer_noise_density: 2.0e-3, accelerometer_random_walk: 3.0e-3,
        gyroscope_noise_density: 1.6968e-4, gyroscope_random_walk: 1.9393e-5, accelerometer_bias_std: 0.05,
        gyroscope_bias_std: 0.005}
  mocap: {rate: 400, latency: 0.005, position_std: 0.001, attitude_std: 0.002, dropout: 0.002}
  rotor_speed: {rate: 500, latency: 0.001, pole_pairs: 7, quantize: true}
  battery: {rate: 100}
link: {baud: 1000000}
mocap: {port: 45454}
start: {position: [-5.0, 4.5, 0.0], yaw: 0.0}   # below the race reference's start (race.yaml's first log row)
progress_period: 0
# The period loop under SCHED_FIFO when allowed (as a flight controller has its core to itself), below the host's
# tick (executive.rt.priority 80), so that a shared machine's time-shared load cannot stall the vehicle.
fifo_priority: 70
