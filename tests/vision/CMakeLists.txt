efference_add_test(NAME test_vision SOURCES farneback_test.cpp attenuate_test.cpp
                   LIBS efference_vision ${OpenCV_LIBS} OpenMP::OpenMP_CXX LABELS unit)
target_include_directories(test_vision SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
