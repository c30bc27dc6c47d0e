# The firmware's own suites live in firmware/tests (firmware builds alone); here, what the repository's build
# checks about it: the Cortex-M7 cross build with no heap (m7_cross_build_test.cmake).
add_test(NAME FirmwareCross.CortexM7BuildLinksNoHeapOrExceptionSymbols
         COMMAND ${CMAKE_COMMAND} -DAGI_SOURCE_DIR=${PROJECT_SOURCE_DIR} -DWORK_DIR=${CMAKE_BINARY_DIR}/test_out/firmware_m7
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/m7_cross_build_test.cmake)
set_tests_properties(FirmwareCross.CortexM7BuildLinksNoHeapOrExceptionSymbols PROPERTIES
                     TIMEOUT 600 PROCESSORS 2
                     PASS_REGULAR_EXPRESSION "Cortex-M7 images link no heap or exception symbols"
                     SKIP_REGULAR_EXPRESSION "SKIP: arm-none-eabi")
