add_library(efference_render renderer.cpp raster.cpp tag_texture.cpp downsample.cpp true_motion.cpp)
target_include_directories(efference_render PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(efference_render PUBLIC efference_scene PRIVATE PkgConfig::APRILTAG)
# No fused multiply-add contraction: the edge tests at exact ties (vertices on pixel
# centres, shared edges) must give the same answer wherever the compiler inlines them, and
# the image bytes must not depend on the build type.
target_compile_options(efference_render PRIVATE -ffp-contract=off)
