# The simulator of the paper: 1 kHz, RK4, quadratic rotors with first-order motors, simple low-level controller.
dt: 0.001                       # 1 kHz, as the paper's simulator
integrator: rk4
rotor_model: {type: quadratic}
low_level_controller: {type: simple, rate_gains: [20, 20, 8]}
ground: {enabled: true, height: 0.0, crash_speed: 2.0}
