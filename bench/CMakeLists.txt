add_executable(bench_readers bench_readers.cpp)
target_link_libraries(bench_readers PRIVATE bodyskin_io benchmark::benchmark)
