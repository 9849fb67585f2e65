# Labels and source masks are pure functions and always build; the rest needs the world
# and the renderer.
efference_add_test(NAME test_generate SOURCES labels_test.cpp scenario_test.cpp pipeline_test.cpp
                   flow_true_test.cpp flow_method_test.cpp
                   LIBS efference_generate efference_data efference_flow efference_render LABELS unit)
# Runs the efference binary (EFFERENCE_BINARY): bad input, determinism through the CLI,
# preview and the bench's JSON keys.
efference_add_test(NAME test_generate_cli SOURCES cli_test.cpp full_disk_cli_test.cpp
                   validation_cli_test.cpp
                   LIBS efference_core nlohmann_json::nlohmann_json LABELS unit)
add_dependencies(test_generate_cli efference)
# A directory as --out is a usage error naming it, before any work (not an I/O error later).
efference_usage_error_test(NAME generate.out_is_directory
                           ARGS "generate ${CMAKE_SOURCE_DIR}/datasets/ds1.toml --out /"
                           EXPECT "--out / is a directory")
