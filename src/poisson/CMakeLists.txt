# Sparse symmetric systems solved with CHOLMOD (SuiteSparse), and the Poisson blend built on
# them: gradient-domain blending of a background into a frame under a mask.
add_library(efference_poisson sparse_matrix.cpp cholmod_solver.cpp poisson_blend.cpp)
target_link_libraries(efference_poisson PUBLIC efference_core PRIVATE SuiteSparse::CHOLMOD)
