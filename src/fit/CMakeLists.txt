add_library(bodyskin_fit STATIC fit_vertices.cpp)
    target_link_libraries(bodyskin_fit PUBLIC bodyskin_core PRIVATE bodyskin_warnings)
        target_include_directories(bodyskin_fit PUBLIC ${PROJECT_SOURCE_DIR} / src)
