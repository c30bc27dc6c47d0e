# One GoogleTest executable per part of the house; each subfolder mirrors the tree and owns its CMakeLists.txt.
include(GoogleTest)

# agi_add_test(NAME <name> SOURCES <files...> LIBS <targets...>)
function(agi_add_test)
  cmake_parse_arguments(T "" "NAME" "SOURCES;LIBS" ${ARGN})
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE ${T_LIBS} agi_options GTest::gtest GTest::gtest_main)
  # Where the repository is, for a test program started by hand (ctest also sets AGI_SOURCE_DIR).
  target_compile_definitions(${T_NAME} PRIVATE AGI_SOURCE_DIR_DEFAULT="${PROJECT_SOURCE_DIR}")
  # Tests read shared data and configs relative to the repository root.
  gtest_discover_tests(${T_NAME} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60
                       PROPERTIES ENVIRONMENT "AGI_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endfunction()

add_subdirectory(support)
foreach(part architecture install firmware core references samplers estimators controllers guards sim bridges perception ipc executive rt_tools hardware)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
