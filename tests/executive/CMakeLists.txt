agi_add_test(NAME executive_test
             SOURCES pilot_test.cpp track_test.cpp flight_test.cpp params_files_test.cpp
             LIBS agi_executive_lib)
# Its own program: it replaces operator new to count allocations.
agi_add_test(NAME forward_pass_allocation_test
             SOURCES forward_pass_allocation_test.cpp
             LIBS agi_executive_lib agi_test_allocation_counter)
