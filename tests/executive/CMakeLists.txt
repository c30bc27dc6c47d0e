agi_add_test(NAME executive_test
             SOURCES pilot_test.cpp track_test.cpp flight_test.cpp params_files_test.cpp
             LIBS agi_executive_lib)
