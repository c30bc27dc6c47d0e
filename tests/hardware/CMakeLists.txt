# The hardware tools: platform budget, thrust-stand identification, serial-port check.
agi_add_test(NAME hardware_test
             SOURCES platform_test.cpp identify_test.cpp serial_check_test.cpp command_test.cpp
             LIBS agi_hardware_tools hardware_commands)

# The serial ports of the vehicle link (agi_hardware) on pseudo-terminal pairs.
agi_add_test(NAME hardware_serial_port_test SOURCES serial_port_test.cpp LIBS agi_hardware)

# The commands as a user runs them.
add_test(NAME HardwareBudget.AgiPrintsTheKingfisherBudget
         COMMAND agi hardware budget hardware/platforms/kingfisher.yaml WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(HardwareBudget.AgiPrintsTheKingfisherBudget PROPERTIES TIMEOUT 60
                     PASS_REGULAR_EXPRESSION "thrust-to-weight     5\\.17.*hover throttle       0\\.44.*flight time          9\\.4 min")
add_test(NAME Identify.AgiIdentifiesTheSampleStand
         COMMAND agi identify hardware/stand/sample_stand.csv --json --no-plot WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(Identify.AgiIdentifiesTheSampleStand PROPERTIES TIMEOUT 60
                     PASS_REGULAR_EXPRESSION "\"torque_coefficient\":0\\.015[67].*\"motor_time_constant\":0\\.03")
add_test(NAME SerialCheck.AgiRunsOnThisMachine COMMAND agi hardware serial-check --json)
set_tests_properties(SerialCheck.AgiRunsOnThisMachine PROPERTIES TIMEOUT 60 PASS_REGULAR_EXPRESSION "^\\{\"ports\":\\[")
