bodyskin_add_test(test_batch SOURCES job_list_test.cpp scan_result_test.cpp LIBS bodyskin_batch)
# End-to-end: runs the bodyskin binary; the scans are simulated from samples/ (no /work/shared).
bodyskin_add_test(test_batch_cli SOURCES batch_cli_test.cpp LIBS bodyskin_batch)
add_dependencies(test_batch_cli bodyskin)
target_compile_definitions(test_batch_cli PRIVATE
  BODYSKIN_MERGE_SUMMARIES="${PROJECT_SOURCE_DIR}/tools/merge-summaries.sh")
