# System benchmarks behind `agi rt-bench`, `agi ipc-bench` and `agi latency-stand` (built with agi, always).
add_library(agi_system_bench STATIC rt_bench.cpp ipc_bench.cpp ipc_bench_command.cpp latency_stand.cpp)
target_link_libraries(agi_system_bench PUBLIC agi_flight agi_runtime agi_sim agi_ipc agi_references agi_rt_tools
                                              agi_allocation_counter)
# The JSON writer and the command lines (header-only, in .cpp files only: not in the installed package).
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
target_link_libraries(agi_system_bench PRIVATE $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>
                                               $<BUILD_INTERFACE:CLI11::CLI11>)
