# The processes beside a flight: `agi estimator`, `agi camera`, `agi perception`, `agi firmware`, and their stop
# signals. Command lines with header-only CLI11, in .cpp files only: private, not in the package.
find_package(CLI11 CONFIG REQUIRED)
add_library(agi_process_signals STATIC process_signals.cpp)
add_library(agi_processes STATIC estimator_process.cpp camera_process.cpp perception_process.cpp)
target_link_libraries(agi_processes PUBLIC agi_ipc_links agi_ipc agi_estimators agi_perception agi_rt_tools
                                            agi_firmware_process agi_betaflight_process agi_process_signals
                                    PRIVATE $<BUILD_INTERFACE:CLI11::CLI11>)

# `agi firmware`: the simulated vehicle behind a serial line (own library: it needs no iceoryx).
add_library(agi_firmware_process STATIC firmware_process.cpp)
target_link_libraries(agi_firmware_process PUBLIC agi_sim agi_vehicle_process_io agi_process_signals agi_rt_tools
                                           PRIVATE $<BUILD_INTERFACE:CLI11::CLI11>)
# `agi betaflight`: the simulated vehicle around the genuine Betaflight SITL (its program's default path from
# tools/betaflight; the SITL is built by `cmake --build build --target betaflight_sitl`, not by ALL).
add_library(agi_betaflight_process STATIC betaflight_process.cpp)
target_link_libraries(agi_betaflight_process PUBLIC agi_vehicle_process_io agi_links agi_process_signals
                                             PRIVATE $<BUILD_INTERFACE:CLI11::CLI11>)
target_compile_definitions(agi_betaflight_process PRIVATE
  AGI_BETAFLIGHT_SITL_ELF_DEFAULT="${AGI_BETAFLIGHT_SITL_ELF}" AGI_BETAFLIGHT_SRC_DEFAULT="${AGI_BETAFLIGHT_SRC}")
# The line end and the motion-capture datagrams both vehicle processes share.
add_library(agi_vehicle_process_io STATIC vehicle_port.cpp mocap_sender.cpp vehicle_args.cpp)
target_link_libraries(agi_vehicle_process_io PUBLIC agi_hardware agi_mocap_packet agi_core agi_rt_tools
                                             PRIVATE $<BUILD_INTERFACE:CLI11::CLI11>)
# GCC 12 with sanitizer instrumentation reports std::variant's inactive members as maybe-uninitialized when
# estimator_process.cpp sorts its vector of timed inputs (a false positive: only the active member is read); the
# warning stays on in the normal build.
if(AGI_SANITIZE)
  set_source_files_properties(estimator_process.cpp PROPERTIES COMPILE_OPTIONS -Wno-maybe-uninitialized)
endif()
