# The executive: time, threads and order, the pilot and pipeline, and the `agi` command line.
add_library(agi_executive_lib STATIC
  pipeline.cpp pilot.cpp moves.cpp executive.cpp mission.cpp mission_reference.cpp track.cpp flight_log.cpp
  flight.cpp reference_report.cpp)
target_link_libraries(agi_executive_lib PUBLIC agi_estimators agi_samplers agi_controllers agi_bridges agi_sim
                                               agi_references agi_core agi_concurrentqueue Threads::Threads)

add_executable(agi main.cpp)
target_link_libraries(agi PRIVATE agi_executive_lib)
target_compile_definitions(agi PRIVATE AGI_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
