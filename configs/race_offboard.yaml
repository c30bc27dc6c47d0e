# The race of race_firmware_serial.yaml flown offboard (the paper's third configuration: the pipeline on a ground
# computer, collective thrust and body rates over a wireless serial link to the vehicle, which forwards them to
# Betaflight; 0.474 m on its race track, more than 75 ms command latency): the executive in real time, the
# offboard bridge on one end of a pty (the ground radio's serial port), `agi betaflight` with `input: offboard` on
# the other (the radio link modelled there, then the genuine Betaflight SITL). Build the SITL first:
# cmake --build build --target betaflight_sitl.
quadrotor: ../hardware/quads/kingfisher.yaml
vehicle:
  args: [betaflight, common/betaflight_vehicle_offboard.yaml, --pty, "{pty}", --mocap-port, "{mocap_port}", --start, "{start}"]
  pty_owner: vehicle
  feedback: none                # the radio carries commands only: the mocap datagrams show the vehicle alive
  baud: 115200                  # the ground radio's serial port (a pty ignores it; the radio model serialises)
  link_timeout: 0.3             # [s] no mocap this long: lost (the machine here stalls up to 0.1 s at times)
  mocap_port: 0
  start_timeout: 60             # the SITL applies its settings and restarts before the line appears
executive:
  rate_hz: 500
  realtime: true
pilot:
  takeoff_height: 1.2
  go_to_speed: 2.0
  # Touchdown through 40 ms of radio delay bounces (the position loop chases the floor): a low, slow vehicle for
  # a short while counts as landed (the pilot then sends the disarmed packet).
  landed_height: 0.15
  landed_speed: 0.6
  landed_time: 0.1
pipeline: common/ekf_dfbc_offboard_pipeline.yaml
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
