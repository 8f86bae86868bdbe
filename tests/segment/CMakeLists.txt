bodyskin_add_test(test_segment SOURCES segment_test.cpp LIBS bodyskin_segment bodyskin_clean bodyskin_simulate bodyskin_io)
# The steps of segment_body alone, on hand-made inputs (src/segment/segment_steps.h).
bodyskin_add_test(test_segment_steps SOURCES segment_steps_test.cpp LIBS bodyskin_segment)
