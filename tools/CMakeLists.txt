# Programs that measure the pipeline against the ground truth (not tests, not benchmarks).
add_executable(evaluate_bodies evaluate_bodies.cpp)
target_link_libraries(evaluate_bodies PRIVATE bodyskin_reconstruct bodyskin_tessellate bodyskin_simulate
                      bodyskin_io bodyskin_core nlohmann_json::nlohmann_json)
target_compile_definitions(evaluate_bodies PRIVATE
  BODYSKIN_DEFAULT_BODIES_DIR="${PROJECT_SOURCE_DIR}/tests/data/bodies")
