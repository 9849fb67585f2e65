add_library(efference_core rng.cpp atomic_file.cpp atomic_dir.cpp output_dir.cpp progress.cpp stop.cpp
            version.cpp)
add_dependencies(efference_core efference_version_header)
target_include_directories(efference_core PUBLIC ${PROJECT_SOURCE_DIR}/src
                                          PRIVATE ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(efference_core PUBLIC OpenMP::OpenMP_CXX)
