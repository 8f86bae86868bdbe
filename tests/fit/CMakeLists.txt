bodyskin_add_test(test_fit SOURCES fit_test.cpp LIBS bodyskin_fit bodyskin_core)
