# The Agilicious reference quadrotor ("Kingfisher" airframe of the paper).
# Sources, cited per number:
#   [P]  Foehn, Kaufmann et al., "Agilicious", Science Robotics 2022 (shared/seeds): 750 g, 4 x 9.5 N static thrust,
#        5.1 x 4.8 in three-blade propellers, motor 2306 2400 kV, motor time constant measured 39.1 ms.
#   [S]  Sun et al., "A Comparative Study of NMPC and DFBC for Quadrotor Agile Flight", IEEE T-RO 2022:
#        0.75 kg, inertia diag(2.5, 2.1, 4.3) g m^2, thrust 0..8.5 N per rotor, c_t = 1.51e-6 N/(rad/s)^2,
#        c_q = 2.37e-8 N m/(rad/s)^2, linear drag k_d = (0.26, 0.28, 0.42) kg/s.
#   [A]  Public Agilicious configuration of the same airframe: rotor offsets (+-0.075, +-0.10) m, motor time
#        constant 0.033 s, minimum rotor speed 150 rad/s.
name: kingfisher
mass: 0.75                         # [kg] [P], [S]
inertia: [0.0025, 0.0021, 0.0043]  # [kg m^2] principal moments [S]
# Rotor order is defined here once and used by the mixer, the simulator and the firmware.
# spin: +1 counter-clockwise seen from above, -1 clockwise; diagonal rotors share a direction.
rotors:
  - {position: [ 0.075, -0.10, 0.0], spin:  1}  # 1 front right [A]
  - {position: [-0.075,  0.10, 0.0], spin:  1}  # 2 back left   [A]
  - {position: [-0.075, -0.10, 0.0], spin: -1}  # 3 back right  [A]
  - {position: [ 0.075,  0.10, 0.0], spin: -1}  # 4 front left  [A]
thrust_map: [1.51e-6, 0.0, 0.0]    # [k2, k1, k0]: f = c_t w^2 [S]
torque_coefficient: 0.0157         # kappa = c_q / c_t = 2.37e-8 / 1.51e-6 [m] [S]
rotor_speed_min: 150.0             # [rad/s] [A]
rotor_speed_max: 2500.0            # [rad/s]: c_t * 2500^2 = 9.44 N, the 9.5 N static thrust of [P]
thrust_min: 0.05                   # [N] per rotor, just above the thrust at rotor_speed_min
thrust_max: 8.5                    # [N] per rotor [S]
motor_time_constant: 0.033         # [s] [A]; [P] measured 39.1 ms on its load cell
body_rate_max: [15.0, 15.0, 5.0]   # [rad/s] roll, pitch, yaw: above the 11.4 rad/s of the TOGT race reference
drag: [0.26, 0.28, 0.42]           # [kg/s] linear body drag [S]
