add_library(efference_sim world.cpp arm.cpp layout.cpp)
target_include_directories(efference_sim PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(efference_sim PUBLIC efference_scene efference_config efference_core efference_robot
                      PRIVATE PkgConfig::ODE)
