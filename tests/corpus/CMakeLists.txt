# The bad-input corpus through the CLI (cases.txt lists file, exit code, message).
bodyskin_add_test(test_corpus SOURCES corpus_test.cpp LIBS bodyskin_io bodyskin_core)
target_compile_definitions(test_corpus PRIVATE BODYSKIN_CORPUS_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
