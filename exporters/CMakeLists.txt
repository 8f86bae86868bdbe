# The exporters: the only place the heavy libraries are included.
#   step_iges/  OpenCASCADE (STEP, IGES)      -> bodyskin_step_iges
#   gltf/       tinygltf + Draco (glTF 2.0)   -> bodyskin_gltf
#   mesh/       STL, OBJ                      -> bodyskin_mesh_export
#   render/     OpenCASCADE V3d (PNG views)   -> bodyskin_render
# bodyskin_export (export.h) picks one of them by the output's extension.
add_subdirectory(mesh)
add_subdirectory(step_iges)
add_subdirectory(gltf)
add_subdirectory(render)

add_library(bodyskin_export STATIC export.cpp)
target_include_directories(bodyskin_export PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(bodyskin_export
  PUBLIC bodyskin_core bodyskin_measure
  PRIVATE bodyskin_step_iges bodyskin_gltf bodyskin_mesh_export bodyskin_tessellate bodyskin_warnings)
