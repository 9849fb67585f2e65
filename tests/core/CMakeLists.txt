efference_add_test(NAME test_core SOURCES rng_test.cpp atomic_file_test.cpp atomic_dir_test.cpp
                   error_test.cpp progress_test.cpp LIBS efference_core)
