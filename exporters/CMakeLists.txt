# The exporters: the only place the heavy libraries are included.
#   step_iges/  OpenCASCADE (STEP, IGES)      -> bodyskin_step_iges
#   gltf/       tinygltf + Draco (glTF 2.0)   -> bodyskin_gltf
#   mesh/       STL, OBJ                      -> bodyskin_mesh_export
# bodyskin_export (export.h) picks one of them by the output's extension.
add_subdirectory(mesh)
add_subdirectory(step_iges)
add_subdirectory(gltf)
