# Variational optical flow and gradient-domain blending on sparse linear systems solved
# with CHOLMOD (SuiteSparse).
add_library(efference_flow sparse_matrix.cpp cholmod_solver.cpp)
target_link_libraries(efference_flow PUBLIC efference_core PRIVATE SuiteSparse::CHOLMOD)
