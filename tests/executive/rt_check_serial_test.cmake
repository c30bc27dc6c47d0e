# `agi rt-check --json` reports the serial ports too: on a fake dev/sys/etc tree with one FTDI adapter whose
# latency timer is the driver's default (16 ms) the serial verdict is WARN with the 1 ms advice; with the timer at
# 1 ms it is OK. Run as: cmake -DAGI=<agi> -DDIR=<scratch folder> -P rt_check_serial_test.cmake
if(NOT AGI OR NOT DIR)
  message(FATAL_ERROR "rt_check_serial_test.cmake: needs -DAGI=<agi binary> -DDIR=<scratch folder>")
endif()
file(REMOVE_RECURSE "${DIR}")
file(MAKE_DIRECTORY "${DIR}/dev" "${DIR}/etc" "${DIR}/sys/bus/usb-serial/devices/ttyUSB0"
     "${DIR}/sys/bus/usb-serial/drivers/ftdi_sio")
file(WRITE "${DIR}/dev/ttyUSB0" "")
# Anyone may read and write it, so that the verdict is the latency timer's whoever runs the test.
file(CHMOD "${DIR}/dev/ttyUSB0" PERMISSIONS OWNER_READ OWNER_WRITE GROUP_READ GROUP_WRITE WORLD_READ WORLD_WRITE)
file(WRITE "${DIR}/etc/group" "root:x:0:\n")
file(WRITE "${DIR}/sys/bus/usb-serial/devices/ttyUSB0/latency_timer" "16\n")
file(CREATE_LINK "../../../../bus/usb-serial/drivers/ftdi_sio" "${DIR}/sys/bus/usb-serial/devices/ttyUSB0/driver"
     SYMBOLIC)

function(rt_check out_var err_var)
  execute_process(COMMAND "${AGI}" rt-check --serial-root "${DIR}" --json
                  OUTPUT_VARIABLE out ERROR_VARIABLE err RESULT_VARIABLE code)
  if(NOT code EQUAL 0)
    message(FATAL_ERROR "agi rt-check exited ${code}:\n${err}")
  endif()
  set(${out_var} "${out}" PARENT_SCOPE)
  set(${err_var} "${err}" PARENT_SCOPE)
endfunction()

function(expect text part what)
  string(FIND "${text}" "${part}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "${what}: '${part}' not found in:\n${text}")
  endif()
endfunction()

rt_check(out err)
string(JSON kernel ERROR_VARIABLE json_error GET "${out}" kernel_release)
if(json_error)
  message(FATAL_ERROR "stdout is not the rt-check JSON (${json_error}):\n${out}")
endif()
string(JSON verdict GET "${out}" serial_verdict)
string(JSON path GET "${out}" serial_ports 0 path)
string(JSON timer GET "${out}" serial_ports 0 latency_timer_ms)
if(NOT verdict STREQUAL "WARN" OR NOT path STREQUAL "${DIR}/dev/ttyUSB0" OR NOT timer EQUAL 16)
  message(FATAL_ERROR "16 ms timer: expected WARN for ${DIR}/dev/ttyUSB0 at 16 ms, got ${verdict} ${path} ${timer}")
endif()
expect("${out}" "echo 1 | sudo tee /sys/bus/usb-serial/devices/ttyUSB0/latency_timer" "the JSON's advice")
expect("${err}" "serial ports" "the text on stderr")
expect("${err}" "serial verdict: WARN" "the text on stderr")

file(WRITE "${DIR}/sys/bus/usb-serial/devices/ttyUSB0/latency_timer" "1\n")
rt_check(out err)
string(JSON verdict GET "${out}" serial_verdict)
if(NOT verdict STREQUAL "OK")
  message(FATAL_ERROR "1 ms timer: expected serial_verdict OK, got ${verdict}:\n${out}")
endif()
file(REMOVE_RECURSE "${DIR}")
message(STATUS "rt-check: 16 ms -> WARN with the advice, 1 ms -> OK")
