efference_add_test(NAME test_report SOURCES report_test.cpp figures_test.cpp compare_test.cpp
                   paper_numbers_test.cpp paper_figures_test.cpp output_set_test.cpp
                   findings_test.cpp findings_qualitative_test.cpp html_report_test.cpp
                   LIBS efference_report)
# The figure test decodes the PNGs it checks.
target_link_libraries(test_report PRIVATE ${OpenCV_LIBS})
target_include_directories(test_report SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
# Runs the efference binary (EFFERENCE_BINARY).
efference_add_test(NAME test_report_cli SOURCES compare_cli_test.cpp)
add_dependencies(test_report_cli efference)
# Figs. 5/6 on a small generated DS1.
efference_add_test(NAME test_report_sequence SOURCES sequence_test.cpp
                   LIBS efference_report efference_generate efference_train)
# Opens a report in headless chromium (skipped without it); runs the efference binary.
efference_add_test(NAME test_report_browser SOURCES report_browser_test.cpp)
add_dependencies(test_report_browser efference)
