efference_add_test(NAME test_data SOURCES dataset_test.cpp reader_reject_test.cpp split_test.cpp
                   LIBS efference_data efference_hdf5 LABELS unit)
