efference_add_test(NAME test_train SOURCES adam_test.cpp checkpoint_test.cpp samples_test.cpp
                   loop_test.cpp trainer_test.cpp self_other_test.cpp LIBS efference_train efference_hdf5 LABELS unit)
# Generates the full DS1 with build/efference and trains 10 epochs on it, six times.
efference_add_test(NAME test_train_slow SOURCES ds1_learning_test.cpp LIBS efference_train
                   LABELS slow)
add_dependencies(test_train_slow efference)
# Not a test: prints the main output's pre-activation while training (docs/model.md).
add_executable(output_probe output_probe.cpp)
target_link_libraries(output_probe PRIVATE efference_train efference_hdf5)
