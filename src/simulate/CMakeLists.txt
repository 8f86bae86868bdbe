add_library(bodyskin_simulate STATIC
  body_line_scanner.cpp
  depth_camera.cpp
  placement.cpp
  pose.cpp
)
target_link_libraries(bodyskin_simulate PUBLIC bodyskin_core PRIVATE bodyskin_sample bodyskin_warnings)
