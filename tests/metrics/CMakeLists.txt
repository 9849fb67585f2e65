efference_add_test(NAME test_metrics SOURCES metrics_test.cpp LIBS efference_metrics LABELS unit)
