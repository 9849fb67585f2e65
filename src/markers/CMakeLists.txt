add_library(efference_markers detector.cpp)
target_include_directories(efference_markers PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(efference_markers PUBLIC efference_core PRIVATE PkgConfig::APRILTAG)
