# Views (render_views.h): PNG pictures of the surface, offscreen through OpenCASCADE's
# V3d viewer and OpenGL (Debian's libocct-visualization-dev; an X display or Xvfb at run
# time). OCCT stays private: render_views.h has no OCCT type.
add_library(bodyskin_render STATIC render_views.cpp)
target_include_directories(bodyskin_render PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(bodyskin_render
  PUBLIC bodyskin_core bodyskin_segment
  PRIVATE bodyskin_tessellate bodyskin_occt TKService TKV3d TKOpenGl bodyskin_warnings)
