add_library(efference_nn kernels.cpp conv.cpp conv_weights.cpp pool.cpp dense.cpp reference_kernels.cpp layout.cpp layers.cpp
            passes.cpp shard_sum.cpp flops.cpp model.cpp)
target_include_directories(efference_nn PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(efference_nn PUBLIC efference_core efference_robot OpenMP::OpenMP_CXX PRIVATE Eigen3::Eigen)
# Eigen's own OpenMP GEMM would make results depend on the thread count.
target_compile_definitions(efference_nn PRIVATE EIGEN_DONT_PARALLELIZE)
