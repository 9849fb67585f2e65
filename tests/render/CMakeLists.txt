efference_add_test(NAME test_render SOURCES renderer_test.cpp true_motion_test.cpp
                   LIBS efference_render efference_sim efference_core)
# The brute-force raster check recomputes the projection: it must round like the library.
target_compile_options(test_render PRIVATE -ffp-contract=off)

# Not a test: previews, occlusion statistics and timing for the world module.
add_executable(world_tool world_tool.cpp)
target_link_libraries(world_tool PRIVATE efference_sim efference_render efference_markers
                      ${OpenCV_LIBS})
target_include_directories(world_tool SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
