agi_add_test(NAME perception_camera_model_test SOURCES camera_model_test.cpp LIBS agi_perception)
# These link the counting operator new (allocation-free frames).
agi_add_test(NAME perception_gate_renderer_test SOURCES gate_renderer_test.cpp
             LIBS agi_perception agi_test_allocation_counter)
agi_add_test(NAME perception_gate_detector_test SOURCES gate_detector_test.cpp
             LIBS agi_perception agi_test_allocation_counter)
