add_library(efference_config config.cpp)
target_link_libraries(efference_config PUBLIC efference_core PRIVATE PkgConfig::TOMLPP)
