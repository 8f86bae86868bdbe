add_executable(bodyskin
  main.cpp
  cli_util.cpp
  cmd_info.cpp
  cmd_simulate.cpp
  cmd_reconstruct.cpp
  cmd_batch.cpp
  debug_output.cpp
)
target_link_libraries(bodyskin PRIVATE bodyskin_batch bodyskin_report bodyskin_reconstruct bodyskin_export bodyskin_render bodyskin_tessellate bodyskin_io bodyskin_simulate bodyskin_core
                      CLI11::CLI11 nlohmann_json::nlohmann_json bodyskin_malloc bodyskin_warnings)
install(TARGETS bodyskin RUNTIME DESTINATION bin)
target_compile_definitions(bodyskin PRIVATE BODYSKIN_VERSION="${PROJECT_VERSION}")
set_target_properties(bodyskin PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
