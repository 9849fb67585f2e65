efference_add_test(NAME test_flow SOURCES sparse_solver_test.cpp LIBS efference_flow LABELS unit)
