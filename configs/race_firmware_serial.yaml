# The race of race.yaml flown over a serial line: the executive in real time, the serial bridge on one end of a
# pty, `agi firmware` on the other (the firmware as a stand-alone process with the simulated vehicle behind it,
# the link's bandwidth emulated at the baud); the EKF fuses the flight controller's IMU feedback and the
# vehicle's motion-capture datagrams (UDP). The flight starts the vehicle process and stops it
# (executive/flight/vehicle_session.hpp). Compare with the same pipeline in process:
#   agi fly configs/race_firmware.yaml   (the firmware as the simulator's low-level controller)
# Paths resolve against this folder.
quadrotor: ../hardware/quads/kingfisher.yaml
vehicle:
  args: [firmware, common/firmware_vehicle_race.yaml, --pty, "{pty}", --mocap-port, "{mocap_port}"]
  pty_owner: vehicle
  baud: 1000000
  link_timeout: 0.3             # [s] no feedback this long: lost (this VM pauses processes up to ~0.1 s at times)
  mocap_port: 0                 # any free port, passed to the vehicle as {mocap_port}
  start_timeout: 10
executive:
  rate_hz: 500
  realtime: true
pilot:
  takeoff_height: 1.2
  go_to_speed: 2.0
pipeline: common/ekf_dfbc_serial_pipeline.yaml
mission:
  track: tracks/race_uzh_7g.yaml
  reference:
    type: race
    approach: 2.5                 # [m] pre/post points before and after each gate centre
    v_max: 16.7                   # [m/s] = 60 km/h
    thrust_margin: 0.85
    yaw_mode: constant
    shrink_evaluations: 600       # greedy per-segment shortening: every segment at its own limit
  hover_before: 1.0
  hover_after: 1.0
