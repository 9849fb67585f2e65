efference_add_test(NAME test_flow
                   SOURCES sparse_solver_test.cpp variational_flow_test.cpp poisson_blend_test.cpp
                   LIBS efference_flow OpenMP::OpenMP_CXX LABELS unit)
