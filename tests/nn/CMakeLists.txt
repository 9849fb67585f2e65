efference_add_test(NAME test_nn SOURCES kernels_test.cpp conv_float_test.cpp model_test.cpp
                   shard_sum_test.cpp
                   LIBS efference_nn Eigen3::Eigen LABELS unit)
efference_add_test(NAME test_nn_gradcheck SOURCES gradcheck_layers_test.cpp
                   gradcheck_model_test.cpp LIBS efference_nn LABELS gradcheck)
# Timing of train_step and of the optimised vs naive kernels (not a test: speed is measured,
# never asserted).
add_executable(nn_bench nn_bench.cpp)
target_link_libraries(nn_bench PRIVATE efference_nn)
# Against the PyTorch peer bench/torch_peer.py (runs /usr/bin/python3 with torch; a few
# seconds), and `efference bench train --peer`.
efference_add_test(NAME test_nn_torch SOURCES torch_peer_test.cpp
                   LIBS efference_nn nlohmann_json::nlohmann_json LABELS golden)
add_dependencies(test_nn_torch efference)
