# Programs that measure the pipeline against the ground truth (not tests, not benchmarks).
# Outside `all` (the top CMakeLists.txt); `measuring_tools` builds every one.
add_custom_target(measuring_tools)
add_executable(evaluate_bodies evaluate_bodies.cpp)
target_link_libraries(evaluate_bodies PRIVATE bodyskin_reconstruct bodyskin_tessellate bodyskin_simulate
                      bodyskin_io bodyskin_core nlohmann_json::nlohmann_json)
target_compile_definitions(evaluate_bodies PRIVATE
  BODYSKIN_DEFAULT_BODIES_DIR="${PROJECT_SOURCE_DIR}/tests/data/bodies")
# Self-intersections of the surface (issue 14): src/measure/crossings.h (CGAL).
target_link_libraries(evaluate_bodies PRIVATE bodyskin_crossings bodyskin_render)

# A STEP file's solid as a CAD kernel checks it before a boolean (issue 14 point 5): OCCT's
# BOPAlgo_ArgumentAnalyzer, through exporters/step_iges/brep.h.
add_executable(check_step_solid check_step_solid.cpp)
target_link_libraries(check_step_solid PRIVATE bodyskin_step_iges bodyskin_occt bodyskin_core)

# The mesh inputs of issue 13 against their own area and volume.
add_executable(evaluate_meshes evaluate_meshes.cpp)
target_link_libraries(evaluate_meshes PRIVATE bodyskin_reconstruct bodyskin_io bodyskin_core)
target_compile_definitions(evaluate_meshes PRIVATE
  BODYSKIN_DEFAULT_MESHES_DIR="${PROJECT_SOURCE_DIR}/tests/data/meshes")

# The generator of tests/data/meshes: meshoptimizer's simplifier (Debian's
# libmeshoptimizer-dev, tools/install-deps.sh) is a dependency of this tool alone, never of
# the library, the CLI or the tests, which read the committed files. Without it the tool is
# not built.
find_package(meshoptimizer CONFIG QUIET)
if(TARGET meshoptimizer::meshoptimizer)
  add_library(bodyskin_scanner_mesh STATIC scanner_mesh.cpp)
  target_link_libraries(bodyskin_scanner_mesh PUBLIC bodyskin_core PRIVATE meshoptimizer::meshoptimizer)
  add_executable(make_scanner_meshes make_scanner_meshes.cpp)
  target_link_libraries(make_scanner_meshes PRIVATE bodyskin_scanner_mesh bodyskin_sample bodyskin_io
                        bodyskin_core)
  target_compile_definitions(make_scanner_meshes PRIVATE
    BODYSKIN_DEFAULT_BODIES_DIR="${PROJECT_SOURCE_DIR}/tests/data/bodies"
    BODYSKIN_DEFAULT_MESHES_DIR="${PROJECT_SOURCE_DIR}/tests/data/meshes")
  # The done-when table of issue 13: generated scanner-like meshes of the bodies in
  # proportions and poses, against their own area and volume.
  add_executable(evaluate_corpus evaluate_corpus.cpp)
  target_link_libraries(evaluate_corpus PRIVATE bodyskin_scanner_mesh bodyskin_reconstruct
                        bodyskin_simulate bodyskin_io bodyskin_core)
  target_compile_definitions(evaluate_corpus PRIVATE
    BODYSKIN_DEFAULT_BODIES_DIR="${PROJECT_SOURCE_DIR}/tests/data/bodies")
else()
  message(STATUS "meshoptimizer not found (libmeshoptimizer-dev): tools/make_scanner_meshes and evaluate_corpus are not built")
endif()

add_dependencies(measuring_tools evaluate_bodies evaluate_meshes check_step_solid)
if(TARGET make_scanner_meshes)
  add_dependencies(measuring_tools make_scanner_meshes evaluate_corpus)
endif()
