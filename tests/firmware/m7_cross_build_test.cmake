# The Cortex-M7 cross build, as CI runs it: configures firmware/ alone with firmware/cortex-m7.cmake into a private
# folder of the build tree, builds it (the static libraries and the two bare-metal images), and checks with
# arm-none-eabi-nm that neither image links an allocator or the exception runtime (malloc, operator new, _sbrk,
# __cxa_*, _Unwind_*), that the images use the hard-float ABI and every library object is for v7E-M with the
# FPv5-D16 FPU, and prints arm-none-eabi-size of both images.
# Skips (SKIP: on stdout) when the cross compiler is not installed.
# Arguments: -DAGI_SOURCE_DIR=<repository> -DWORK_DIR=<private build folder>
foreach(v AGI_SOURCE_DIR WORK_DIR)
  if(NOT ${v})
    message(FATAL_ERROR "m7_cross_build_test: -D${v}=... is required")
  endif()
endforeach()
find_program(ARM_GXX arm-none-eabi-g++)
find_program(ARM_NM arm-none-eabi-nm)
find_program(ARM_SIZE arm-none-eabi-size)
find_program(ARM_READELF arm-none-eabi-readelf)
if(NOT ARM_GXX OR NOT ARM_NM OR NOT ARM_SIZE OR NOT ARM_READELF)
  # STATUS goes to stdout, where ctest's SKIP_REGULAR_EXPRESSION looks.
  message(STATUS "SKIP: arm-none-eabi-g++, -nm, -size or -readelf not found (Debian: apt-get install "
                 "gcc-arm-none-eabi libstdc++-arm-none-eabi-newlib binutils-arm-none-eabi)")
  return()
endif()

function(run what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "m7_cross_build_test: ${what} failed (${rc}):\n${out}\n${err}")
  endif()
  set(last_output "${out}" PARENT_SCOPE)
endfunction()

# The folder is kept between runs: the second build is incremental (and ccache, when present, is warm).
set(launcher "")
find_program(CCACHE ccache)
if(CCACHE)
  set(launcher "-DCMAKE_CXX_COMPILER_LAUNCHER=${CCACHE}" "-DCMAKE_C_COMPILER_LAUNCHER=${CCACHE}")
endif()
run("configure firmware/ for the Cortex-M7" ${CMAKE_COMMAND} -S "${AGI_SOURCE_DIR}/firmware" -B "${WORK_DIR}"
    "-DCMAKE_TOOLCHAIN_FILE=${AGI_SOURCE_DIR}/firmware/cortex-m7.cmake" -DCMAKE_BUILD_TYPE=Release ${launcher})
run("build" ${CMAKE_COMMAND} --build "${WORK_DIR}" -j2)

set(images control/firmware_m7_image.elf node/firmware_m7_node_image.elf)
set(sizes "")
foreach(image ${images})
  set(elf "${WORK_DIR}/${image}")
  if(NOT EXISTS "${elf}")
    message(FATAL_ERROR "m7_cross_build_test: ${elf} was not built")
  endif()
  run("nm ${image}" "${ARM_NM}" -C "${elf}")
  set(symbols "${last_output}")
  # A symbol that must be there, so that an empty or unreadable table cannot pass the check below.
  string(FIND "${symbols}" "LowLevelLoop::step" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "m7_cross_build_test: ${image} has no LowLevelLoop::step: not the image expected")
  endif()
  string(REGEX MATCHALL "[^\n]*(malloc|operator new|_sbrk|__cxa_|_Unwind_)[^\n]*" heap "${symbols}")
  if(heap)
    string(REPLACE ";" "\n" heap "${heap}")
    message(FATAL_ERROR "m7_cross_build_test: ${image} links heap or exception symbols:\n${heap}")
  endif()
  run("readelf ${image}" "${ARM_READELF}" -h "${elf}")
  string(FIND "${last_output}" "hard-float ABI" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "m7_cross_build_test: ${image} is not built for the hard-float ABI:\n${last_output}")
  endif()
  run("size ${image}" "${ARM_SIZE}" "${elf}")
  string(APPEND sizes "${last_output}")
endforeach()
# Every object of the static libraries (what a board's own firmware would link) is for the Cortex-M7 with its
# double-precision FPU: the toolchain's flags reached every target.
foreach(lib protocol/libagi_firmware_protocol.a control/libagi_firmware_control.a node/libagi_firmware_node.a)
  run("readelf ${lib}" "${ARM_READELF}" -A "${WORK_DIR}/${lib}")
  string(REGEX MATCHALL "\nFile: " objects "${last_output}")
  string(REGEX MATCHALL "Tag_CPU_arch: v7E-M\n" m7 "${last_output}")
  string(REGEX MATCHALL "Tag_FP_arch: FPv5/FP-D16" fpu "${last_output}")
  list(LENGTH objects n_objects)
  list(LENGTH m7 n_m7)
  list(LENGTH fpu n_fpu)
  if(n_objects EQUAL 0 OR NOT n_m7 EQUAL n_objects OR NOT n_fpu EQUAL n_objects)
    message(FATAL_ERROR "m7_cross_build_test: ${lib}: ${n_objects} objects, ${n_m7} for v7E-M, ${n_fpu} with "
                        "FPv5-D16:\n${last_output}")
  endif()
endforeach()
message(STATUS "Cortex-M7 images link no heap or exception symbols, hard-float ABI; arm-none-eabi-size:\n${sizes}")
