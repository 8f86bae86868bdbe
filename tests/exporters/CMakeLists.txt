add_subdirectory(mesh)
add_subdirectory(step_iges)
add_subdirectory(gltf)
# The views run Mesa's OpenGL and an X server, neither instrumented: not built in the
# sanitizer build (tools/run-sanitizers.sh).
if(NOT BODYSKIN_SANITIZED)
  add_subdirectory(render)
endif()
