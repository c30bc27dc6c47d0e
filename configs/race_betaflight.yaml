# The race of race_firmware_serial.yaml flown through the genuine Betaflight firmware (the paper's second
# configuration: Betaflight driven over SBUS, 0.385 m on its race track): the executive in real time, the SBUS
# bridge on one end of a pty, `agi betaflight` on the other (the Betaflight SITL as the simulated vehicle's flight
# controller; started by the flight and stopped with it); the host's EKF runs on motion capture alone (nothing
# comes back over SBUS). Build the SITL first: cmake --build build --target betaflight_sitl.
# Compare: agi compare configs/race_firmware_serial.yaml configs/race_betaflight.yaml configs/race_offboard.yaml
quadrotor: ../hardware/quads/kingfisher.yaml
vehicle:
  args: [betaflight, common/betaflight_vehicle_sbus.yaml, --pty, "{pty}", --mocap-port, "{mocap_port}", --start, "{start}"]
  pty_owner: vehicle
  feedback: none                # SBUS is one-way: the mocap datagrams show the vehicle alive
  baud: 115200                  # the host side of a pty ignores it; the vehicle emulates the 100000-baud line
  link_timeout: 0.3             # [s] no mocap this long: lost (the machine here stalls up to 0.1 s at times)
  mocap_port: 0
  start_timeout: 60             # the SITL applies its settings and restarts before the line appears
executive:
  rate_hz: 500
  realtime: true
pilot:
  takeoff_height: 1.2
  go_to_speed: 2.0
pipeline: common/ekf_dfbc_sbus_pipeline.yaml
mission:
  track: tracks/race_uzh_7g.yaml
  reference:
    type: race
    approach: 2.5                 # [m] pre/post points before and after each gate centre
    v_max: 16.7                   # [m/s] = 60 km/h
    thrust_margin: 0.85
    yaw_mode: constant
    shrink_evaluations: 600       # greedy per-segment shortening: every segment at its own limit
  arm_after: 1.5                  # Betaflight wants a live receiver with the arm switch low before it arms
  hover_before: 1.0
  hover_after: 1.0
  timeout: 90
