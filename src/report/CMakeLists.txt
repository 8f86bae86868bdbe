# The report of `bodyskin reconstruct --report` (report.schema.json): the figures read back
# (report_figures: core and JSON only, for the batch, which links no pipeline), and the
# writer (report: from a ReconstructRun).
add_library(bodyskin_report_figures STATIC report_figures.cpp)
target_include_directories(bodyskin_report_figures PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(bodyskin_report_figures PUBLIC bodyskin_core nlohmann_json::nlohmann_json
                      PRIVATE bodyskin_warnings)
add_library(bodyskin_report STATIC report.cpp)
target_link_libraries(bodyskin_report PUBLIC bodyskin_reconstruct bodyskin_report_figures
                      nlohmann_json::nlohmann_json PRIVATE bodyskin_warnings)
