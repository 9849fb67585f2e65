efference_add_test(NAME test_report SOURCES report_test.cpp LIBS efference_report)
