cmake_minimum_required(VERSION 3.22)
project(agile_flight_stack VERSION 0.1.0 LANGUAGES CXX)
include(GNUInstallDirs)

# Build layout: every binary lands in build/bin so that README commands do not depend on the folder tree.
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(AGI_BUILD_TESTS "Build the GoogleTest suite" ON)
option(AGI_BUILD_BENCH "Build the Google Benchmark programs" ON)
set(AGI_SANITIZE "" CACHE STRING "Sanitizer build: '' (none), 'address' (ASan+UBSan) or 'thread' (TSan)")

# Dependencies: Debian packages only, found through their CMake configs (no vendored copies, no downloads).
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(Threads REQUIRED)
find_package(iceoryx_posh CONFIG REQUIRED)
find_package(iceoryx_hoofs CONFIG REQUIRED)
# concurrentqueue ships no CMake config: it is header-only at <concurrentqueue/concurrentqueue.h>.
find_path(CONCURRENTQUEUE_INCLUDE_DIR concurrentqueue/concurrentqueue.h REQUIRED)
add_library(agi_concurrentqueue INTERFACE)
target_include_directories(agi_concurrentqueue SYSTEM INTERFACE $<BUILD_INTERFACE:${CONCURRENTQUEUE_INCLUDE_DIR}>
                                                                $<INSTALL_INTERFACE:${CONCURRENTQUEUE_INCLUDE_DIR}>)

# Include root and Eigen for our targets and for whoever links them (also once installed: include/agi).
add_library(agi_options INTERFACE)
target_include_directories(agi_options INTERFACE $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
                                                 $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/agi>)
target_link_libraries(agi_options INTERFACE Eigen3::Eigen)

# Warnings are errors in our code, and sanitizer flags go to our code: both are PRIVATE to each of our targets
# (agi_apply_private_flags at the end), so that a project linking the installed libraries inherits neither.
set(AGI_WARNING_FLAGS -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Woverloaded-virtual
                      -Wnull-dereference -Werror)
if(AGI_SANITIZE STREQUAL "address")
  set(AGI_SANITIZE_COMPILE -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  set(AGI_SANITIZE_LINK -fsanitize=address,undefined)
elseif(AGI_SANITIZE STREQUAL "thread")
  set(AGI_SANITIZE_COMPILE -fsanitize=thread -fno-omit-frame-pointer)
  set(AGI_SANITIZE_LINK -fsanitize=thread)
elseif(NOT AGI_SANITIZE STREQUAL "")
  message(FATAL_ERROR "AGI_SANITIZE must be '', 'address' or 'thread', got '${AGI_SANITIZE}'")
endif()

# Parts of the house, in dependency order (see DESIGN.md). A part that is not written yet is simply absent.
set(AGI_MODULES core references samplers estimators controllers guards sim bridges perception)
foreach(part IN LISTS AGI_MODULES)
  if(EXISTS ${PROJECT_SOURCE_DIR}/modules/${part}/CMakeLists.txt)
    add_subdirectory(modules/${part})
  endif()
endforeach()
# The Betaflight SITL, an external program built on demand; before the executive, whose `agi betaflight` vehicle
# process is told where the program lands (AGI_BETAFLIGHT_SITL_ELF).
add_subdirectory(tools/betaflight)
foreach(part firmware hardware ipc rt_tools bench/system executive)
  if(EXISTS ${PROJECT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()

if(AGI_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(AGI_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

# The include arrows of DESIGN.md, checked on every build (tests/architecture/check_arrows.cmake).
add_custom_target(agi_check_arrows ALL
                  COMMAND ${CMAKE_COMMAND} -DAGI_SOURCE_DIR=${PROJECT_SOURCE_DIR}
                          -P ${PROJECT_SOURCE_DIR}/tests/architecture/check_arrows.cmake
                  COMMENT "Checking that includes follow the arrows of DESIGN.md" VERBATIM)

# Our targets: private warnings and sanitizer flags, agi:: aliases, and the installed package (agiConfig.cmake:
# find_package(agi CONFIG REQUIRED), then link agi::sim, agi::controllers, ...).
function(agi_collect_targets dir out)
  get_property(targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
  get_property(subdirs DIRECTORY ${dir} PROPERTY SUBDIRECTORIES)
  foreach(sub IN LISTS subdirs)
    agi_collect_targets(${sub} sub_targets)
    list(APPEND targets ${sub_targets})
  endforeach()
  set(${out} ${targets} PARENT_SCOPE)
endfunction()
agi_collect_targets(${PROJECT_SOURCE_DIR} agi_all_targets)
set(agi_installed_targets agi_options agi_concurrentqueue)
foreach(t IN LISTS agi_all_targets)
  get_target_property(type ${t} TYPE)
  get_target_property(dir ${t} SOURCE_DIR)
  # firmware/ sets its own (stricter) flags and includes nothing of ours: it gets neither agi_options nor ours.
  string(FIND "${dir}" "${PROJECT_SOURCE_DIR}/firmware" in_firmware)
  if((type STREQUAL "STATIC_LIBRARY" OR type STREQUAL "EXECUTABLE") AND NOT in_firmware EQUAL 0)
    target_compile_options(${t} PRIVATE ${AGI_WARNING_FLAGS} ${AGI_SANITIZE_COMPILE})
    target_link_options(${t} PRIVATE ${AGI_SANITIZE_LINK})
    get_target_property(linked ${t} LINK_LIBRARIES)
    if(NOT "agi_options" IN_LIST linked)
      target_link_libraries(${t} PRIVATE agi_options)
    endif()
  endif()
  if(type STREQUAL "STATIC_LIBRARY" AND t MATCHES "^agi_" AND NOT t MATCHES "^agi_test_")
    string(REGEX REPLACE "^agi_" "" short ${t})
    if(NOT TARGET agi::${short})
      add_library(agi::${short} ALIAS ${t})
    endif()
    set_target_properties(${t} PROPERTIES EXPORT_NAME ${short})
    list(APPEND agi_installed_targets ${t})
  endif()
endforeach()
set_target_properties(agi_options PROPERTIES EXPORT_NAME options)
set_target_properties(agi_concurrentqueue PROPERTIES EXPORT_NAME concurrentqueue)
install(TARGETS ${agi_installed_targets} EXPORT agiTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
if(TARGET agi)
  install(TARGETS agi RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
foreach(part modules executive ipc rt_tools firmware hardware bench/system)
  if(IS_DIRECTORY ${PROJECT_SOURCE_DIR}/${part})
    get_filename_component(parent ${part} DIRECTORY)
    install(DIRECTORY ${part} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/agi/${parent}
            FILES_MATCHING PATTERN "*.hpp" PATTERN "tests" EXCLUDE)
  endif()
endforeach()
install(DIRECTORY hardware/ DESTINATION ${CMAKE_INSTALL_DATADIR}/agi/hardware FILES_MATCHING PATTERN "*.yaml")
install(EXPORT agiTargets NAMESPACE agi:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/agi)
include(CMakePackageConfigHelpers)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/agiConfig.cmake.in ${PROJECT_BINARY_DIR}/agiConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/agi)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/agiConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/agiConfig.cmake ${PROJECT_BINARY_DIR}/agiConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/agi)
