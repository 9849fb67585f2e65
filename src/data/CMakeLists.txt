add_library(efference_data samples.cpp split.cpp schema.cpp hdf5_util.cpp dataset_writer.cpp dataset_reader.cpp)
target_link_libraries(efference_data PUBLIC efference_core efference_robot PRIVATE efference_hdf5)
