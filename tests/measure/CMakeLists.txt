# Measure and tessellate tests; the closed test surfaces are built in test_surfaces.h.
bodyskin_add_test(test_measure SOURCES coverage_test.cpp measure_test.cpp tessellate_test.cpp LIBS bodyskin_measure bodyskin_tessellate)
