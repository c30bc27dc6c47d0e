# The vehicle process of race_offboard.yaml (`agi betaflight`, executive/processes/betaflight_process.hpp): the
# paper's third configuration. The host's offboard packets (43 bytes, 100 Hz) enter the ground radio's serial port
# at 115200 baud; the radio link to the vehicle is modelled here (serialisation, a constant radio latency with
# jitter, bursts of lost packets), and the onboard side forwards each packet's collective thrust and body rates to
# the genuine Betaflight SITL as RC (its link-loss failsafe disarms). The same vehicle, IMU and mocap as
# betaflight_vehicle_sbus.yaml; the flight passes where it stands with --start.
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
  fifo_priority: 60
  loop_fifo_priority: 60
  rc_period: 0.05               # [s] the RC packet repeats this often without a new packet; each packet goes out as it arrives
input:
  type: offboard
  link_loss_timeout_s: 0.1        # 10 packets in a row at 100 Hz
  link:
    baud: 115200
    bits_per_byte: 10
    # Radio latency beyond serialisation: the paper measures more than 75 ms command-to-thrust offboard against
    # about 40 ms through Betaflight on board, so the radio adds some 35 ms (a Laird RM024-class modem buffers
    # and retries); modelled as 25 ms constant plus gamma jitter (mean 5 ms, std 3 ms) on top of the 3.7 ms a
    # packet takes on the line and the 100 Hz packet period.
    constant_delay_s: 0.025
    jitter: {distribution: gamma, mean_s: 0.005, std_s: 0.003}
    loss: {p_good_to_bad: 0.01, p_bad_to_good: 0.5, loss_good: 0.0, loss_bad: 1.0}   # ~2 % loss in short bursts
    capacity: 16
    seed: 1
mocap: {port: 45454}
start: {position: [0.0, 0.0, 0.0], yaw: 0.0}      # --start overrides it
progress_period: 0
