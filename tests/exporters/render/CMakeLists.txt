# The views (exporters/render): the sample body rendered offscreen, the PNGs read back by
# OpenCASCADE's image reader. Needs an X display or Xvfb (tools/install-deps.sh).
bodyskin_add_test(test_render SOURCES render_test.cpp
  LIBS bodyskin_render bodyskin_reconstruct bodyskin_io bodyskin_occt TKService COST 15)
