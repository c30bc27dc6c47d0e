add_library(agi_bridges STATIC sim_bridge.cpp serial_bridge.cpp serial_feedback.cpp bridge_registry.cpp
                                betaflight_sitl_packets.cpp sbus_codec.cpp sbus_bridge.cpp offboard_packet.cpp
                                radio_link_model.cpp offboard_vehicle.cpp offboard_bridge.cpp offboard_serial_bridge.cpp)
target_link_libraries(agi_bridges PUBLIC agi_core agi_sim agi_firmware_protocol)

# The vehicle process -> host motion-capture datagram: pure codec, only the firmware's CRC and byte writers.
add_library(agi_mocap_packet STATIC mocap_packet.cpp)
target_link_libraries(agi_mocap_packet PUBLIC agi_options agi_firmware_protocol)
