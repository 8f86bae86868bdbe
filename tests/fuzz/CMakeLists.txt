# Fuzz targets (one per reader, one through the pipeline, one for batch manifests) and
# their replay test.
#
# The replay test (fuzz_regression_test) is part of every test build. The
# libFuzzer executables are built only with -DBODYSKIN_FUZZ=ON and clang, in a
# build whose CMAKE_CXX_FLAGS carry -fsanitize=fuzzer-no-link,address,undefined
# (tools/run-fuzz.sh configures build-fuzz so); the top CMakeLists adds this
# folder for them.
# cli_util.cpp: the option checks of the bodyskin command (option_value).
add_library(bodyskin_fuzz_targets STATIC fuzz_targets.cpp ${PROJECT_SOURCE_DIR}/src/cli/cli_util.cpp)
target_link_libraries(bodyskin_fuzz_targets PUBLIC bodyskin_io bodyskin_reconstruct bodyskin_batch
                      CLI11::CLI11 nlohmann_json::nlohmann_json PRIVATE bodyskin_warnings)
target_include_directories(bodyskin_fuzz_targets PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# Test code, compiled as the tests are, except where it is fuzzed (it needs its coverage).
if(NOT BODYSKIN_FUZZ)
  target_compile_options(bodyskin_fuzz_targets PRIVATE ${BODYSKIN_TEST_COMPILE_OPTIONS})
endif()

if(BODYSKIN_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "BODYSKIN_FUZZ needs clang (libFuzzer): configure with CXX=clang++")
  endif()
  foreach(target ply pcd text obj stl reconstruct manifest names option_value)
    add_executable(fuzz_${target} fuzz_main.cpp)
    target_compile_definitions(fuzz_${target} PRIVATE BODYSKIN_FUZZ_TARGET=${target})
    target_link_libraries(fuzz_${target} PRIVATE bodyskin_fuzz_targets bodyskin_warnings)
    target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  endforeach()
endif()

if(BODYSKIN_BUILD_TESTS AND TARGET GTest::gtest_main)
  bodyskin_add_test(test_fuzz_replay SOURCES fuzz_regression_test.cpp LIBS bodyskin_fuzz_targets)
  target_compile_definitions(test_fuzz_replay PRIVATE BODYSKIN_FUZZ_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
endif()
