cmake_minimum_required(VERSION 3.25)
project(bodyskin VERSION 0.1.0 LANGUAGES CXX)

# bodyskin: whole-body scan -> watertight bicubic B-spline patch surface.
# Every dependency comes from Debian 12 packages (see tools/install-deps.sh).

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(BODYSKIN_BUILD_TESTS "Build the GoogleTest suites" ON)
option(BODYSKIN_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(BODYSKIN_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" OFF)
option(BODYSKIN_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; tools/run-fuzz.sh)" OFF)
option(BODYSKIN_SANITIZED "The build is instrumented (tools/sanitizer-build.sh): the tests take their smaller inputs" OFF)
option(BODYSKIN_UNITY_BUILD "Compile each target's sources as one unit: every file includes Eigen, most OpenCASCADE, CLI11 or GoogleTest, parsed once per target instead of once per file (the Release build's CPU time about halves)" ON)
set(BODYSKIN_TEST_COMPILE_OPTIONS "-O1" CACHE STRING "Compile options of the test programs' own sources, after the build type's; the code under test keeps the build type's -O. Their time is in the libraries they call, and -O1 compiles them in half the time of -O3 (tools/sanitizer-build.sh: no fuzzer coverage)")
option(BODYSKIN_TBBMALLOC "Link the programs with TBB's scalable malloc (off for sanitizer builds)" ON)
option(BODYSKIN_LLD "Link with lld where the compiler takes -fuse-ld=lld (Debian's lld: a third of GNU ld's time on the test programs)" ON)
if(BODYSKIN_LLD)
  include(CheckLinkerFlag)
  check_linker_flag(CXX "-fuse-ld=lld" BODYSKIN_HAVE_LLD)
  if(BODYSKIN_HAVE_LLD)
    add_link_options(-fuse-ld=lld)
  endif()
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)

# The programs allocate through TBB's scalable malloc (libtbbmalloc_proxy replaces
# malloc/new process-wide when linked): OpenCASCADE's STEP and IGES translators make
# and free millions of small objects, and glibc's malloc costs them about a fifth of
# their time (bench/bench_export). Sanitizers bring their own malloc: turn it off there.
add_library(bodyskin_malloc INTERFACE)
if(BODYSKIN_TBBMALLOC)
  find_package(TBB REQUIRED COMPONENTS tbbmalloc_proxy)
  target_link_libraries(bodyskin_malloc INTERFACE
    "-Wl,--push-state,--no-as-needed" TBB::tbbmalloc_proxy "-Wl,--pop-state")
endif()

add_library(bodyskin_warnings INTERFACE)
target_compile_options(bodyskin_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                       -Wno-sign-conversion $<$<BOOL:${BODYSKIN_WARNINGS_AS_ERRORS}>:-Werror>)

set(CMAKE_UNITY_BUILD ${BODYSKIN_UNITY_BUILD})
add_subdirectory(src)
add_subdirectory(exporters)
add_subdirectory(freecad_plugin)
# The measuring programs (evaluate_*, make_scanner_meshes): not run instrumented, and not
# part of `all` (no test runs them; ~30 s of the build): `cmake --build build --target
# measuring_tools`, or one of them by name.
if(NOT BODYSKIN_SANITIZED)
  add_subdirectory(tools EXCLUDE_FROM_ALL)
endif()

if(BODYSKIN_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

if(BODYSKIN_FUZZ AND NOT BODYSKIN_BUILD_TESTS)
  add_subdirectory(tests/fuzz)
endif()

if(BODYSKIN_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
