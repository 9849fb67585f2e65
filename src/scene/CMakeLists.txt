add_library(efference_scene INTERFACE)
target_include_directories(efference_scene INTERFACE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(efference_scene INTERFACE Eigen3::Eigen)
