# glTF writer: read back in C++ (tinygltf for plain files, draco::Decoder for Draco), and
# checked in node by the Khronos validator and draco3d (js/, installed by `npm ci` in
# tools/run-tests.sh).
find_package(TinyGLTF REQUIRED)
find_package(draco REQUIRED)
bodyskin_add_test(test_gltf_export SOURCES gltf_export_test.cpp
  LIBS bodyskin_gltf bodyskin_reconstruct bodyskin_io TinyGLTF::TinyGLTF draco::draco
       nlohmann_json::nlohmann_json)
target_include_directories(test_gltf_export PRIVATE ${PROJECT_SOURCE_DIR}/tests/measure)

add_executable(write_sample_gltf write_sample_gltf.cpp)
target_link_libraries(write_sample_gltf PRIVATE bodyskin_gltf bodyskin_reconstruct bodyskin_io
                      bodyskin_warnings)
target_compile_definitions(write_sample_gltf PRIVATE BODYSKIN_SAMPLES_DIR="${BODYSKIN_SAMPLES_DIR}")
target_compile_options(write_sample_gltf PRIVATE ${BODYSKIN_TEST_COMPILE_OPTIONS})

set(gltf_sample_dir ${CMAKE_CURRENT_BINARY_DIR}/gltf_sample)
set(gltf_js_dir ${CMAKE_CURRENT_SOURCE_DIR}/js)
add_test(NAME gltf_sample_write COMMAND write_sample_gltf ${gltf_sample_dir})
set_tests_properties(gltf_sample_write PROPERTIES FIXTURES_SETUP gltf_sample COST 30)  # see bodyskin_add_test
find_program(BODYSKIN_NODE NAMES node nodejs)
if(BODYSKIN_NODE)
  add_test(NAME gltf_node_check
           COMMAND ${BODYSKIN_NODE} ${gltf_js_dir}/check_gltf.mjs
                   ${gltf_sample_dir}/plain.glb ${gltf_sample_dir}/plain.gltf
                   ${gltf_sample_dir}/draco.glb ${gltf_sample_dir}/draco.gltf)
else()
  # Not a skip: the check is part of the suite, so its absence fails it, saying why.
  add_test(NAME gltf_node_check
           COMMAND sh -c "echo 'gltf_node_check: node (Node.js) not found; tools/install-deps.sh installs it' >&2; exit 1")
endif()
set_tests_properties(gltf_node_check PROPERTIES FIXTURES_REQUIRED gltf_sample TIMEOUT 600 COST 25)
