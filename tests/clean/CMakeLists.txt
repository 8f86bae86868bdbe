bodyskin_add_test(test_clean SOURCES clean_test.cpp LIBS bodyskin_clean bodyskin_simulate bodyskin_io)

# bench_clean: clean_scan timed on dense simulated scans (a program, not a test).
if(BODYSKIN_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_executable(bench_clean clean_bench.cpp)
  target_link_libraries(bench_clean PRIVATE bodyskin_clean bodyskin_simulate bodyskin_io
                        benchmark::benchmark bodyskin_warnings)
  target_compile_definitions(bench_clean PRIVATE
    BODYSKIN_BODIES_DIR="${BODYSKIN_BODIES_DIR}"
    BODYSKIN_SAMPLES_DIR="${BODYSKIN_SAMPLES_DIR}")
endif()
