bodyskin_add_test(test_report SOURCES report_test.cpp LIBS bodyskin_report)
