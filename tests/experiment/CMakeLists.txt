# `efference run` through the binary on a small job.
efference_add_test(NAME test_experiment_cli SOURCES run_cli_test.cpp output_dir_cli_test.cpp
                   LIBS efference_core efference_hdf5
                   LABELS unit)
add_dependencies(test_experiment_cli efference)
