# The Betaflight SITL in the loop. Its ports are fixed (one instance per machine): every test carries
# RESOURCE_LOCK betaflight within a ctest run, and BetaflightSitl takes the flock /tmp/agi-betaflight.lock across
# runs and work trees. The SITL is built into the build tree on first use (tools/betaflight/build_sitl.sh).
add_executable(betaflight_sitl_test betaflight_sitl_test.cpp)
target_link_libraries(betaflight_sitl_test PRIVATE agi_links agi_options GTest::gtest GTest::gtest_main)
target_compile_definitions(betaflight_sitl_test PRIVATE
  AGI_SOURCE_DIR_DEFAULT="${PROJECT_SOURCE_DIR}"
  AGI_BETAFLIGHT_SRC_DEFAULT="${AGI_BETAFLIGHT_SRC}"
  AGI_BETAFLIGHT_BUILD_DIR="${AGI_BETAFLIGHT_BUILD_DIR}"
  AGI_BETAFLIGHT_BUILD_SCRIPT="${AGI_BETAFLIGHT_BUILD_SCRIPT}")
gtest_discover_tests(betaflight_sitl_test WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60
                     PROPERTIES ENVIRONMENT "AGI_SOURCE_DIR=${PROJECT_SOURCE_DIR}" RESOURCE_LOCK betaflight
                                TIMEOUT 300 RUN_SERIAL TRUE)

# The SBUS serial settings on a pseudo-terminal.
agi_add_test(NAME sbus_port_test SOURCES sbus_port_test.cpp LIBS agi_links util)

# The latency stand through the three configurations' real paths (vehicle processes, lines, bridges, firmware).
add_executable(betaflight_path_test betaflight_path_test.cpp)
target_link_libraries(betaflight_path_test PRIVATE agi_flight agi_options GTest::gtest GTest::gtest_main)
target_compile_definitions(betaflight_path_test PRIVATE
  AGI_SOURCE_DIR_DEFAULT="${PROJECT_SOURCE_DIR}" AGI_BINARY="$<TARGET_FILE:agi>"
  AGI_BETAFLIGHT_SITL_ELF="${AGI_BETAFLIGHT_SITL_ELF}" AGI_TEST_OUT="${CMAKE_BINARY_DIR}/test_out")
add_dependencies(betaflight_path_test agi)
gtest_discover_tests(betaflight_path_test WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60
                     PROPERTIES ENVIRONMENT "AGI_SOURCE_DIR=${PROJECT_SOURCE_DIR}" RESOURCE_LOCK betaflight
                                TIMEOUT 300 RUN_SERIAL TRUE)

# Flights through the genuine Betaflight: `agi fly` starts `agi betaflight` (the SITL as the flight controller)
# on the other end of a pty and writes SBUS frames to it. Skipped without the SITL program (the vehicle says so).
foreach(flight hover_betaflight)
  add_test(NAME BetaflightSitlFlight.${flight}_CompletesThroughSbusOverAPty
           COMMAND agi fly configs/${flight}.yaml --json --quiet --no-plot --out ${CMAKE_BINARY_DIR}/test_out/${flight}
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(BetaflightSitlFlight.${flight}_CompletesThroughSbusOverAPty PROPERTIES
    PASS_REGULAR_EXPRESSION "\"completed\": true, \"failure\": null, \"rmse_m\": 0\\.0[0-4].*\"tx_dropped\": 0.*\"flight_controller\": \"Betaflight / SITL"
    SKIP_REGULAR_EXPRESSION "the Betaflight SITL program; there is none"
    TIMEOUT 120 RUN_SERIAL TRUE RESOURCE_LOCK betaflight)
endforeach()
