bodyskin_add_test(test_simulate SOURCES body_line_scanner_test.cpp depth_camera_test.cpp pose_test.cpp
  LIBS bodyskin_simulate bodyskin_sample bodyskin_io)
