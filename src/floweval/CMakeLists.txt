# `efference flow-eval`: the flow estimators (vision's Farneback, flow's variational) against
# the simulator's true motion stored in a dataset; `efference bench flow`: their speed.
add_library(efference_floweval flow_eval.cpp flow_eval_format.cpp bench.cpp)
target_link_libraries(efference_floweval
  PUBLIC efference_core nlohmann_json::nlohmann_json
  PRIVATE efference_data efference_config efference_generate efference_vision efference_flow
          efference_render efference_nn)
