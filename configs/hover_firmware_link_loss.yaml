# Hover over the serial line (as race_firmware_serial.yaml), and the link is cut mid-hover, at t = 4 s: the host
# stops writing and reading the serial line (`vehicle.cut_link_at`; `agi firmware` has no option to cut it from
# the vehicle's side yet). The flight controller's command watchdog (0.2 s) engages its failsafe; the host sees
# no feedback for link_timeout (0.15 s): the link is lost, the IMU stops, the EKF's estimate goes stale and the pilot enters FAILSAFE (no backup pipeline: a backup
# would need measurements too). The summary reports the link loss, when the host detected it and the vehicle
# process's exit report.
quadrotor: ../hardware/quads/kingfisher.yaml
vehicle:
  args: [firmware, common/firmware_vehicle_hover.yaml, --pty, "{pty}", --mocap-port, "{mocap_port}"]
  pty_owner: vehicle
  baud: 1000000
  link_timeout: 0.15            # [s] above the ~0.1 s pauses of this VM, below the FC's 0.2 s command timeout
  mocap_port: 0
  start_timeout: 10
  cut_link_at: 4.0              # [s] executive time: the host stops writing and reading the serial line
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
