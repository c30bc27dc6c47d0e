# The simulator of a vehicle whose flight controller is the genuine Betaflight SITL (`agi betaflight`): rigid body,
# motors and rotors at 1 kHz; no low_level_controller, Betaflight is it (its motor outputs drive our motors through
# the ESC curve of modules/bridges/betaflight_sitl_packets.hpp).
dt: 0.001
integrator: rk4
rotor_model: {type: quadratic}
ground: {enabled: true, height: 0.0, crash_speed: 2.0}
