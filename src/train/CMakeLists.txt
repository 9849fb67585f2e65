# The trainer: the loop, the optimizer, checkpoints, in-memory and file data, the benchmark.
add_library(efference_train adam.cpp checkpoint.cpp samples.cpp loop.cpp loader.cpp trainer.cpp
            job.cpp bench.cpp preflight.cpp evaluate.cpp)
# The PyTorch peer of `efference bench train --peer`, in the source tree it was built from.
set_source_files_properties(bench.cpp PROPERTIES COMPILE_DEFINITIONS
  EFFERENCE_PEER_SCRIPT="${PROJECT_SOURCE_DIR}/bench/torch_peer.py")
# sqrt without errno, so Adam's element loop vectorises (sqrt and division are correctly
# rounded either way: the same bits).
set_source_files_properties(adam.cpp PROPERTIES COMPILE_OPTIONS -fno-math-errno)
target_link_libraries(efference_train PUBLIC efference_core efference_config efference_robot
                      efference_metrics efference_nn efference_data
                      PRIVATE nlohmann_json::nlohmann_json)
