# A hover through the genuine Betaflight firmware: the executive in real time, the SBUS bridge on one end of a pty,
# `agi betaflight` on the other (the Betaflight SITL as the flight controller of the simulated vehicle; started by
# the flight and stopped with it: executive/flight/vehicle_session.hpp); the host's EKF runs on motion capture
# alone (nothing comes back over SBUS). Build the SITL first: cmake --build build --target betaflight_sitl.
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
  reference: {type: hover, position: [0.0, 0.0, 1.5], yaw: 0.0, duration: 5.0}
  arm_after: 1.5                # Betaflight wants a live receiver with the arm switch low before it arms
  hover_before: 0.5
  hover_after: 0.5
  timeout: 30
