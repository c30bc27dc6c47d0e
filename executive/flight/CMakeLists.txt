# A flight composed from one YAML file: mission, its reference, logs, summary, `agi compare`, and a vehicle that
# lives in another process behind a serial line (vehicle_session, vehicle_source).
add_library(agi_flight STATIC flight.cpp flight_run.cpp flight_summary.cpp mission.cpp mission_reference.cpp
            path_latency_stand.cpp
                              flight_log.cpp compare.cpp vehicle_session.cpp vehicle_source.cpp)
target_link_libraries(agi_flight PUBLIC agi_runtime agi_ipc_links agi_input_log agi_references agi_links_serial)
# The JSON writer and the command line of `agi compare` (header-only, in .cpp files only: not in the package).
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
target_link_libraries(agi_flight PRIVATE $<BUILD_INTERFACE:nlohmann_json::nlohmann_json> $<BUILD_INTERFACE:CLI11::CLI11>)
