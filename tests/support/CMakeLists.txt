# Helpers shared by the test programs. Linking agi_test_allocation_counter replaces the program's operator new.
add_library(agi_test_allocation_counter STATIC allocation_counter.cpp)
target_link_libraries(agi_test_allocation_counter PUBLIC agi_options)
