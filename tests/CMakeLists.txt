include(GoogleTest)

# Tests find the ground-truth bodies (tests/data/bodies, in the repository), the scanner-like
# meshes made from them (tests/data/meshes) and the bundled sample through these. Nothing in the build reads outside the repository; a test whose data
# is missing fails, it does not skip.
set(BODYSKIN_BODIES_DIR "${PROJECT_SOURCE_DIR}/tests/data/bodies")
set(BODYSKIN_SAMPLES_DIR "${PROJECT_SOURCE_DIR}/samples")
set(BODYSKIN_MESHES_DIR "${PROJECT_SOURCE_DIR}/tests/data/meshes")
set(BODYSKIN_LIMBS_DIR "${PROJECT_SOURCE_DIR}/tests/data/limbs")

# bodyskin_add_test(NAME SOURCES... LIBS... [COST SECONDS])
# COST: about how long each of its tests runs; ctest -j starts the costliest first, so that
# on a fresh clone (no timings from an earlier run) the long ones do not start last.
function(bodyskin_add_test name)
  cmake_parse_arguments(T "" "COST" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest_main bodyskin_warnings)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)  # test_files.h
  target_compile_options(${name} PRIVATE ${BODYSKIN_TEST_COMPILE_OPTIONS})  # after the build type's -O
  target_compile_definitions(${name} PRIVATE
    BODYSKIN_BODIES_DIR="${BODYSKIN_BODIES_DIR}"
    BODYSKIN_SAMPLES_DIR="${BODYSKIN_SAMPLES_DIR}"
    BODYSKIN_MESHES_DIR="${BODYSKIN_MESHES_DIR}"
    BODYSKIN_LIMBS_DIR="${BODYSKIN_LIMBS_DIR}"
    BODYSKIN_CLI="$<TARGET_FILE:bodyskin>"
    BODYSKIN_SANITIZED=$<BOOL:${BODYSKIN_SANITIZED}>)
  if(T_COST)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES COST ${T_COST})
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
  endif()
endfunction()

add_subdirectory(core)
add_subdirectory(io)
add_subdirectory(simulate)
add_subdirectory(sample)
add_subdirectory(clean)
add_subdirectory(segment)
add_subdirectory(grid)
add_subdirectory(join)
add_subdirectory(fit)
add_subdirectory(patch)
add_subdirectory(untangle)
add_subdirectory(measure)
add_subdirectory(tessellate)
add_subdirectory(reconstruct)
add_subdirectory(report)
add_subdirectory(cli)
add_subdirectory(exporters)
add_subdirectory(freecad)
add_subdirectory(batch)
add_subdirectory(corpus)
add_subdirectory(fuzz)

# The sources follow the project's .clang-format (STYLE.md).
find_program(BODYSKIN_CLANG_FORMAT NAMES clang-format clang-format-14 REQUIRED)
file(GLOB_RECURSE BODYSKIN_FORMATTED_SOURCES CONFIGURE_DEPENDS
     ${PROJECT_SOURCE_DIR}/src/*.cpp ${PROJECT_SOURCE_DIR}/src/*.h
     ${PROJECT_SOURCE_DIR}/exporters/*.cpp ${PROJECT_SOURCE_DIR}/exporters/*.h
     ${PROJECT_SOURCE_DIR}/tests/*.cpp ${PROJECT_SOURCE_DIR}/tests/*.h
     ${PROJECT_SOURCE_DIR}/tools/*.cpp ${PROJECT_SOURCE_DIR}/bench/*.cpp)
add_test(NAME clang_format COMMAND ${BODYSKIN_CLANG_FORMAT} --dry-run --Werror ${BODYSKIN_FORMATTED_SOURCES})

# The README's reliability table is counted from this build's test list; it must match.
if(NOT BODYSKIN_SANITIZED)
  find_package(Python3 REQUIRED COMPONENTS Interpreter)
  add_test(NAME readme_reliability_counts
           COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/reliability_counts.py
                   ${PROJECT_BINARY_DIR} --check ${PROJECT_SOURCE_DIR}/README.md)
endif()
