# Port I/O of the hardware bridges and of external firmware: threads, termios, sockets (the encode/decode is in
# modules/bridges). agi_links: the Betaflight SITL process and its real-time loop. agi_links_serial: the serial
# link of the serial bridge (raw port or pty, reader and writer threads) and the motion-capture datagram
# receiver of a vehicle process.
add_library(agi_links STATIC betaflight_sitl.cpp betaflight_sitl_loop.cpp sbus_port.cpp)
target_link_libraries(agi_links PUBLIC agi_bridges agi_sim agi_core agi_rt_tools agi_options Threads::Threads)
add_library(agi_links_serial STATIC serial_link.cpp mocap_receiver.cpp)
target_link_libraries(agi_links_serial PUBLIC agi_loop agi_bridges agi_mocap_packet agi_hardware)
