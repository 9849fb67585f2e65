add_library(efference_generate scenario.cpp episode.cpp pipeline.cpp preview.cpp bench.cpp)
target_link_libraries(efference_generate
  PUBLIC efference_core efference_config efference_data efference_vision efference_sim
         efference_render efference_scene efference_flow
  PRIVATE OpenMP::OpenMP_CXX ${OpenCV_LIBS})
target_include_directories(efference_generate SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(efference_generate PRIVATE
  EFFERENCE_DATASETS_DIR="${PROJECT_SOURCE_DIR}/datasets")
