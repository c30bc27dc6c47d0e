agi_add_test(NAME executive_test
             SOURCES pilot_test.cpp track_test.cpp flight_test.cpp params_files_test.cpp multirate_test.cpp
                     pipeline_cascade_test.cpp cascade_flight_test.cpp
             LIBS agi_flight)
# Its own program: it replaces operator new to count allocations.
agi_add_test(NAME forward_pass_allocation_test
             SOURCES forward_pass_allocation_test.cpp
             LIBS agi_flight agi_test_allocation_counter)
# The executive's tracepoints in a flight (its own program: it owns the process-wide tracer).
agi_add_test(NAME trace_flight_test SOURCES trace_flight_test.cpp LIBS agi_flight)
# The guard on its own.
agi_add_test(NAME guard_test SOURCES guard_test.cpp LIBS agi_flight)
# Guard trips and pipeline switches in the pilot, lockstep and real-time; counts allocations (its own program).
agi_add_test(NAME pipeline_switch_test SOURCES pipeline_switch_test.cpp
             LIBS agi_flight agi_test_allocation_counter)
# The real-time loop, its thread set-up and its lock-free edges.
agi_add_test(NAME rt_loop_test SOURCES rt_loop_test.cpp LIBS agi_loop)
# The executive's real-time mode; counts operator new and pthread_mutex_lock per thread (its own program: both are
# replaced program-wide).
agi_add_test(NAME rt_executive_test SOURCES rt_executive_test.cpp
             LIBS agi_flight agi_test_allocation_counter agi_test_mutex_counter)
# Input log and deterministic replay; counts allocations while recording (its own program).
agi_add_test(NAME replay_test SOURCES replay_test.cpp LIBS agi_replay agi_test_allocation_counter)

# The command line as a user runs it.
add_test(NAME Agi.FlyRaceCompletes
         COMMAND agi fly configs/race.yaml --json --quiet --no-plot --out ${CMAKE_BINARY_DIR}/test_out/race
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(Agi.FlyRaceCompletes PROPERTIES PASS_REGULAR_EXPRESSION "\"completed\": true" TIMEOUT 120)
add_test(NAME Agi.FlyRaceGuardEndsWithTheGuardTrip
         COMMAND agi fly configs/race_guard.yaml --json --quiet --no-plot --out ${CMAKE_BINARY_DIR}/test_out/race_guard
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(Agi.FlyRaceGuardEndsWithTheGuardTrip PROPERTIES
                     PASS_REGULAR_EXPRESSION "\"completed\": false, \"failure\": \"guard: the watched estimate left the box; the backup pipeline held hover, then landed\""
                     TIMEOUT 120)
add_test(NAME Agi.BadConfigurationNamesFileAndKey
         COMMAND agi fly tests/executive/data/bad_rate.yaml --quiet --no-plot
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(Agi.BadConfigurationNamesFileAndKey PROPERTIES
                     PASS_REGULAR_EXPRESSION "bad_rate.yaml:[0-9]+: key 'executive.rate_hz' = '5'" TIMEOUT 60)
add_test(NAME Agi.RtBenchShortRunHasNoAllocationsInTheLoop
         COMMAND agi rt-bench --rate 1000 --duration 2 --windows 1 --json
                 --out ${CMAKE_BINARY_DIR}/test_out/rt_bench
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(Agi.RtBenchShortRunHasNoAllocationsInTheLoop PROPERTIES
                     PASS_REGULAR_EXPRESSION "\"allocations_in_loop\": 0," TIMEOUT 120 RUN_SERIAL TRUE)
add_test(NAME Agi.RtCheckReportsTheSerialPortsAndTheFtdiLatencyTimer
         COMMAND ${CMAKE_COMMAND} -DAGI=$<TARGET_FILE:agi> -DDIR=${CMAKE_BINARY_DIR}/test_out/rt_check_serial
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/rt_check_serial_test.cmake)
set_tests_properties(Agi.RtCheckReportsTheSerialPortsAndTheFtdiLatencyTimer PROPERTIES TIMEOUT 60)
add_test(NAME Agi.CompareFliesOneMissionWithSeveralPipelines
         COMMAND agi compare configs/circle.yaml --pipeline configs/common/geometric_pipeline.yaml
                 --pipeline configs/common/geometric_pipeline.yaml --quiet --no-plot --json
                 --out ${CMAKE_BINARY_DIR}/test_out/compare
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(Agi.CompareFliesOneMissionWithSeveralPipelines PROPERTIES
                     PASS_REGULAR_EXPRESSION "circle@geometric_pipeline_1 +geometric +yes.*\"flights\": \\[\\{\"name\": \"circle@geometric_pipeline\", \"completed\": true"
                     TIMEOUT 120)
add_test(NAME Agi.LatencyStandRecoversTheConfiguredDelays
         COMMAND agi latency-stand --json
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(Agi.LatencyStandRecoversTheConfiguredDelays PROPERTIES
                     PASS_REGULAR_EXPRESSION "\"name\": \"offboard\", \"dead_time_ms\": 4[12]\\.[0-9]+, \"tau_ms\": 3[23]\\.[0-9]+"
                     TIMEOUT 120)
add_test(NAME Agi.FlyHoverRecordsItsInputs
         COMMAND agi fly configs/hover.yaml --record-inputs --json --quiet --no-plot
                 --out ${CMAKE_BINARY_DIR}/test_out/hover_replay
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(Agi.FlyHoverRecordsItsInputs PROPERTIES
                     PASS_REGULAR_EXPRESSION "\"inputs\": \"[^\"]*hover_replay/flight_inputs.bin\"" TIMEOUT 120
                     FIXTURES_SETUP hover_inputs)
add_test(NAME Agi.ReplayOfARecordedFlightIsBitIdentical
         COMMAND agi replay ${CMAKE_BINARY_DIR}/test_out/hover_replay/flight_inputs.bin --json
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(Agi.ReplayOfARecordedFlightIsBitIdentical PROPERTIES
                     PASS_REGULAR_EXPRESSION "replay: [0-9]+ ticks, every command bit-identical" TIMEOUT 120
                     FIXTURES_REQUIRED hover_inputs)
add_test(NAME Agi.ReplayWithAChangedGainNamesTheFirstTickAndField
         COMMAND agi replay ${CMAKE_BINARY_DIR}/test_out/hover_replay/flight_inputs.bin
                 --set "pipeline.controller.kp=[25, 25, 25]"
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(Agi.ReplayWithAChangedGainNamesTheFirstTickAndField PROPERTIES
                     PASS_REGULAR_EXPRESSION "replay: first difference at tick [0-9]+ \\(t = [0-9.]+ s, pilot TAKEOFF\\): command\\.thrusts\\[[0-3]\\] recorded .* replayed .*replay: [0-9]+ of [0-9]+ ticks differ"
                     TIMEOUT 120 FIXTURES_REQUIRED hover_inputs)

# A real-time flight on an estimator in another process; kill -9 of it mid-flight (iceoryx: serialised with the
# other iceoryx tests; it spawns `agi roudi` and `agi estimator`).
agi_add_iceoryx_test(NAME ipc_flight_test SOURCES ipc_flight_test.cpp LIBS agi_flight)
target_compile_definitions(ipc_flight_test PRIVATE AGI_BINARY_PATH="$<TARGET_FILE:agi>")
add_dependencies(ipc_flight_test agi)
# `agi estimator` as a process (RouDi as `agi roudi`): estimates of a simulated circle against the truth, a kill -9
# and restart under the same name, configuration errors, no RouDi. Every test carries RESOURCE_LOCK iceoryx.
agi_add_iceoryx_test(NAME estimator_process_test SOURCES estimator_process_test.cpp
                     LIBS agi_processes agi_flight agi_ipc agi_rt_tools)
target_compile_definitions(estimator_process_test PRIVATE AGI_BINARY="$<TARGET_FILE:agi>")
add_dependencies(estimator_process_test agi)
# `agi camera` and `agi perception` as child processes around an `agi roudi` child, watched by DetectionMonitor
# (and the pieces without IPC). RESOURCE_LOCK iceoryx via agi_add_iceoryx_test (tests/ipc/CMakeLists.txt).
agi_add_iceoryx_test(NAME perception_process_test SOURCES perception_process_test.cpp
                     LIBS agi_processes agi_flight agi_ipc agi_rt_tools)
target_compile_definitions(perception_process_test PRIVATE AGI_BINARY="$<TARGET_FILE:agi>")
add_dependencies(perception_process_test agi)
add_subdirectory(links)

# The serial link (executive/links) on a pty pair against a fake flight controller.
agi_add_test(NAME serial_link_test SOURCES serial_link_test.cpp LIBS agi_links_serial)
# The measurements of a vehicle elsewhere: feedback and mocap stamps, truth, link loss (fake firmware on a pty).
agi_add_test(NAME vehicle_source_test SOURCES vehicle_source_test.cpp LIBS agi_flight)

# Flights over a serial line: `agi fly` starts `agi firmware` on the other end of a pty (vehicle_session.hpp).
add_test(NAME SerialFlight.HoverOverTheWireCompletes
         COMMAND agi fly configs/hover_firmware_serial.yaml --json --quiet --no-plot
                 --out ${CMAKE_BINARY_DIR}/test_out/hover_firmware_serial
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(SerialFlight.HoverOverTheWireCompletes PROPERTIES
                     PASS_REGULAR_EXPRESSION "\"completed\": true.*\"link\": \\{\"tx_bytes\": [1-9][0-9]*, \"tx_frames\": [1-9][0-9]*, \"tx_dropped\": 0.*\"rx_corrupt\": 0,.*\"link_lost\": false"
                     TIMEOUT 90 RUN_SERIAL TRUE)
add_test(NAME SerialFlight.HoverLinkCutIsDetectedAndTheFirmwareFailsSafe
         COMMAND agi fly configs/hover_firmware_link_loss.yaml --json --quiet --no-plot
                 --out ${CMAKE_BINARY_DIR}/test_out/hover_firmware_link_loss
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(SerialFlight.HoverLinkCutIsDetectedAndTheFirmwareFailsSafe PROPERTIES
                     PASS_REGULAR_EXPRESSION "\"completed\": false.*\"link_lost\": true, \"link_lost_detected_t\": 4\\.[0-2]"
                     TIMEOUT 90 RUN_SERIAL TRUE)

# A traced hover over the wire: the link's frame_queued / frame_written reach the trace, and `agi trace report`
# shows the serial transfer as the chain's stage serial_tx. The flight need not complete for that (a traced
# real-time flight on a loaded 2-core VM may lose its link in a stall); the report needs command frames only.
add_test(NAME SerialFlight.HoverOverTheWireWritesATrace
         COMMAND agi fly configs/hover_firmware_serial.yaml --trace --json --quiet --no-plot
                 --out ${CMAKE_BINARY_DIR}/test_out/hover_firmware_serial_trace
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(SerialFlight.HoverOverTheWireWritesATrace PROPERTIES
                     PASS_REGULAR_EXPRESSION "\"trace\": \"[^\"]*hover_firmware_serial_trace/flight.trace\""
                     TIMEOUT 90 RUN_SERIAL TRUE FIXTURES_SETUP serial_trace)
add_test(NAME SerialFlight.TraceReportShowsTheSerialTransferStage
         COMMAND agi trace report ${CMAKE_BINARY_DIR}/test_out/hover_firmware_serial_trace/flight.trace --json --no-plot
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(SerialFlight.TraceReportShowsTheSerialTransferStage PROPERTIES
                     PASS_REGULAR_EXPRESSION "\"serial_tx\":\\{\"count\":[1-9][0-9]*,\"min_us\":[0-9.]+,\"p50_us\":[0-9.]+,\"p99_us\":[0-9.]+,\"p999_us\":[0-9.]+,\"max_us\":[0-9.]+"
                     TIMEOUT 60 FIXTURES_REQUIRED serial_trace)

# `agi firmware --pty` as a child process, this test as the host on the pseudo-terminal and the mocap receiver.
agi_add_test(NAME firmware_process_test SOURCES firmware_process_test.cpp
             LIBS agi_hardware agi_mocap_packet agi_firmware_protocol agi_rt_tools)
target_compile_definitions(firmware_process_test PRIVATE AGI_BINARY="$<TARGET_FILE:agi>")
add_dependencies(firmware_process_test agi)

# Numeric options: a bad or unbounded value is refused naming the option, before any work (a hang before).
function(agi_bounded_option_test name regex)
  add_test(NAME Agi.Bounded${name} COMMAND agi ${ARGN} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(Agi.Bounded${name} PROPERTIES PASS_REGULAR_EXPRESSION "${regex}" TIMEOUT 30)
endfunction()
agi_bounded_option_test(PlanRefusesATinyDtNamingIt "agi plan: --dt: expected a number in \\[0.0001, 1\\], got '1e-300'"
                        plan configs/race.yaml --dt 1e-300 --csv ${CMAKE_BINARY_DIR}/test_out/plan_tiny_dt.csv)
agi_bounded_option_test(PlanRefusesADtThatIsNotANumberNamingIt "agi plan: --dt: expected a number in \\[0.0001, 1\\], got 'abc'"
                        plan configs/race.yaml --dt abc)
agi_bounded_option_test(PlanRefusesMoreRowsThanTheCsvReaderTakes
                        "agi plan: --dt: 0.0001 s over the reference's 12.654 s gives 126545 rows: expected at most 100000 rows"
                        plan configs/race.yaml --dt 0.0001 --csv ${CMAKE_BINARY_DIR}/test_out/plan_rows.csv)
agi_bounded_option_test(RtBenchRefusesAnEndlessDuration "agi rt-bench: --duration: expected a number in \\[1, 86400\\], got '1e300'"
                        rt-bench --duration 1e300)
agi_bounded_option_test(RtCheckRefusesACoreNoCpuSetHolds "agi rt-check: --cpu: expected an integer in \\[-1, 1023\\], got '99999999999'"
                        rt-check --cpu 99999999999)
agi_bounded_option_test(FirmwareDurationNamesTheOption "--duration: expected a number in \\[0, 1e\\+06\\], got 'abc'"
                        firmware configs/vehicles/firmware.yaml --pty ${CMAKE_BINARY_DIR}/test_out/never_made_pty --duration abc)
agi_bounded_option_test(IdentifySeedNamesTheOption "--seed: expected an integer >= 0, got '-1'" identify --seed -1)
