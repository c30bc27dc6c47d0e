# Helpers shared by the test programs. Linking agi_test_allocation_counter replaces the program's operator new.
add_library(agi_test_allocation_counter INTERFACE)
target_link_libraries(agi_test_allocation_counter INTERFACE agi_allocation_counter)
