agi_add_test(NAME core_math_test SOURCES math_test.cpp LIBS agi_core)
agi_add_test(NAME core_integrator_test SOURCES integrator_test.cpp LIBS agi_core)
agi_add_test(NAME core_params_test SOURCES params_test.cpp LIBS agi_core)
agi_add_test(NAME core_quadrotor_test SOURCES quadrotor_test.cpp LIBS agi_core)
