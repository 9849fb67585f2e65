# `efference run` through the binary on a small job.
efference_add_test(NAME test_experiment_cli SOURCES run_cli_test.cpp output_dir_cli_test.cpp redetect_cli_test.cpp
                   sweep_cli_test.cpp
                   reliability_cli_test.cpp
                   LIBS efference_core efference_hdf5
                   LABELS unit)
add_dependencies(test_experiment_cli efference)
# Preloaded by the kill tests: signals the program at its Nth rename.
add_library(efference_rename_signal SHARED ${PROJECT_SOURCE_DIR}/tests/common/rename_signal.c)
target_link_libraries(efference_rename_signal PRIVATE ${CMAKE_DL_LIBS})
add_dependencies(test_experiment_cli efference_rename_signal)
target_compile_definitions(test_experiment_cli PRIVATE
  EFFERENCE_RENAME_SHIM="$<TARGET_FILE:efference_rename_signal>")
