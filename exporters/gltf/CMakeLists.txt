# glTF 2.0 writer with KHR_draco_mesh_compression (Draco 1.5 encodes; the JSON is written
# with nlohmann_json). tinygltf 2.7 reads the files back in the tests: its stream writer
# can only embed buffers as base64 data URIs (no .bin beside a .gltf) and its file writer
# opens the final names itself, which AtomicOutput's temp-and-rename rules out.
find_package(draco REQUIRED)
add_library(bodyskin_gltf STATIC
  gltf_export.cpp
)
target_include_directories(bodyskin_gltf PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(bodyskin_gltf
  PUBLIC bodyskin_core bodyskin_tessellate bodyskin_measure
  PRIVATE draco::draco nlohmann_json::nlohmann_json bodyskin_warnings)
