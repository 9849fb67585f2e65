efference_add_test(NAME test_robot SOURCES robot_test.cpp LIBS efference_robot LABELS unit)
