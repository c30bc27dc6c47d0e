# Take off, hover for five seconds, land: over the serial line, as race_firmware_serial.yaml flies (the vehicle
# process `agi firmware` on the other end of a pty, the EKF on its IMU feedback and the mocap datagrams).
quadrotor: ../hardware/quads/kingfisher.yaml
vehicle:
  args: [firmware, common/firmware_vehicle_hover.yaml, --pty, "{pty}", --mocap-port, "{mocap_port}"]
  pty_owner: vehicle
  baud: 1000000
  link_timeout: 0.3             # [s] no feedback this long: lost (this VM pauses processes up to ~0.1 s at times)
  mocap_port: 0
  start_timeout: 10
executive:
  rate_hz: 500
  realtime: true
pilot:
  takeoff_height: 1.2
  go_to_speed: 2.0
pipeline: common/ekf_dfbc_serial_pipeline.yaml
mission:
  reference: {type: hover, position: [0.0, 0.0, 1.5], yaw: 0.0, duration: 5.0}
  hover_before: 0.5
  hover_after: 0.5
  timeout: 20
