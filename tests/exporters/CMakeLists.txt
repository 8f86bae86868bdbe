add_subdirectory(mesh)
add_subdirectory(step_iges)
add_subdirectory(gltf)
