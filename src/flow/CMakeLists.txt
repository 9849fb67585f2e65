# Variational optical flow and gradient-domain blending on sparse linear systems solved
# with CHOLMOD (SuiteSparse).
add_library(efference_flow sparse_matrix.cpp cholmod_solver.cpp gray_image.cpp horn_schunck.cpp
            variational_flow.cpp flow_field.cpp poisson_blend.cpp synthetic.cpp)
target_link_libraries(efference_flow PUBLIC efference_core PRIVATE SuiteSparse::CHOLMOD)
