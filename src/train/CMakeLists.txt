# The trainer. The model (efference_nn) and the dataset reader (efference_data) are linked
# when those modules exist; the loop, optimizer, checkpoints and in-memory data need neither.
add_library(efference_train adam.cpp checkpoint.cpp joint_limits.cpp samples.cpp metrics.cpp
            loop.cpp loader.cpp trainer.cpp job.cpp bench.cpp preflight.cpp)
# The PyTorch peer of `efference bench train --peer`, in the source tree it was built from.
set_source_files_properties(bench.cpp PROPERTIES COMPILE_DEFINITIONS
  EFFERENCE_PEER_SCRIPT="${PROJECT_SOURCE_DIR}/bench/torch_peer.py")
target_link_libraries(efference_train PUBLIC efference_core efference_config)
foreach(dep nn data)
  if(TARGET efference_${dep})
    target_link_libraries(efference_train PUBLIC efference_${dep})
  endif()
endforeach()
