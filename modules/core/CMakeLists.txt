add_library(agi_core STATIC params.cpp quadrotor.cpp bounded_file.cpp yaml_document.cpp)
target_link_libraries(agi_core PUBLIC agi_options yaml-cpp)
