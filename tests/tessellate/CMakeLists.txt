# Tessellate tests; the closed test surfaces are measure's (tests/measure/test_surfaces.h).
bodyskin_add_test(test_tessellate SOURCES tessellate_test.cpp LIBS bodyskin_measure bodyskin_tessellate)
