# Real-time tooling: RT readiness check, latency statistics, cyclictest and stress-ng runners (see README.md).
add_library(agi_rt_tools STATIC
  rt_check.cpp latency_stats.cpp cyclictest.cpp child_process.cpp text_util.cpp)
target_link_libraries(agi_rt_tools PUBLIC agi_core agi_options Threads::Threads)
