# Batch conversion: the job list (inputs, manifests, ids, shards), the worker pool that runs
# one `bodyskin reconstruct` child process per scan, and the summaries. No OCCT, no FreeCAD.
add_library(bodyskin_batch STATIC
  job_list.cpp
  scan_result.cpp
  worker.cpp
  run_batch.cpp
  scan_key.cpp
  input_guard.cpp
)
# xxHash (libxxhash-dev) for the scan hash that resume keys on.
find_path(XXHASH_INCLUDE_DIR xxhash.h REQUIRED)
find_library(XXHASH_LIBRARY xxhash REQUIRED)
target_include_directories(bodyskin_batch PUBLIC ${PROJECT_SOURCE_DIR}/src
                           PRIVATE ${PROJECT_SOURCE_DIR} ${XXHASH_INCLUDE_DIR})
target_link_libraries(bodyskin_batch PUBLIC bodyskin_core bodyskin_report_figures nlohmann_json::nlohmann_json
                      PRIVATE ${XXHASH_LIBRARY} bodyskin_warnings)
