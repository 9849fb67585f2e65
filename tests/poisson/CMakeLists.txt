efference_add_test(NAME test_poisson SOURCES sparse_solver_test.cpp poisson_blend_test.cpp
                   LIBS efference_poisson efference_flow OpenMP::OpenMP_CXX LABELS unit)
