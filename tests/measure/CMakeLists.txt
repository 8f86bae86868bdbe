# Measure tests; the closed test surfaces are built in test_surfaces.h (the tessellate and
# exporter tests use them too).
bodyskin_add_test(test_measure SOURCES coverage_test.cpp measure_test.cpp LIBS bodyskin_measure bodyskin_tessellate)
bodyskin_add_test(test_crossings SOURCES crossings_test.cpp LIBS bodyskin_crossings bodyskin_measure bodyskin_tessellate)
target_include_directories(test_crossings PRIVATE ${PROJECT_SOURCE_DIR}/tests/measure)
