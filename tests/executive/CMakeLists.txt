agi_add_test(NAME executive_test
             SOURCES pilot_test.cpp track_test.cpp flight_test.cpp params_files_test.cpp multirate_test.cpp
             LIBS agi_executive_lib)
# Its own program: it replaces operator new to count allocations.
agi_add_test(NAME forward_pass_allocation_test
             SOURCES forward_pass_allocation_test.cpp
             LIBS agi_executive_lib agi_test_allocation_counter)
# The real-time loop, its thread set-up and its lock-free edges.
agi_add_test(NAME rt_loop_test SOURCES rt_loop_test.cpp LIBS agi_executive_lib)
# The executive's real-time mode; counts operator new and pthread_mutex_lock per thread (its own program: both are
# replaced program-wide).
agi_add_test(NAME rt_executive_test SOURCES rt_executive_test.cpp
             LIBS agi_executive_lib agi_test_allocation_counter ${CMAKE_DL_LIBS})
