efference_add_test(NAME test_markers SOURCES detector_test.cpp
                   LIBS efference_markers efference_render efference_sim OpenMP::OpenMP_CXX)
