# Batch conversion: the job list (inputs, manifests, ids, shards), the worker pool that runs
# one `bodyskin reconstruct` child process per scan, and the summaries. No OCCT, no FreeCAD.
add_library(bodyskin_batch STATIC
  job_list.cpp
  scan_result.cpp
  worker.cpp
  run_batch.cpp
)
target_include_directories(bodyskin_batch PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(bodyskin_batch PUBLIC bodyskin_core nlohmann_json::nlohmann_json
                      PRIVATE bodyskin_warnings)
