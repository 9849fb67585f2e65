# Unit tests of the parts that need no model (a stand-in model in fake_model.hpp) always
# build; the tests with nn::Model and dataset files join when those modules exist.
set(TRAIN_TEST_SOURCES adam_test.cpp checkpoint_test.cpp samples_test.cpp loop_test.cpp)
set(TRAIN_TEST_LIBS efference_train)
if(TARGET efference_nn AND TARGET efference_data)
  list(APPEND TRAIN_TEST_SOURCES trainer_test.cpp)
  list(APPEND TRAIN_TEST_LIBS efference_hdf5)
endif()
efference_add_test(NAME test_train SOURCES ${TRAIN_TEST_SOURCES} LIBS ${TRAIN_TEST_LIBS}
                   LABELS unit)
if(TARGET efference_nn AND TARGET efference_data)
  # Generates the full DS1 with build/efference and trains 10 epochs on it, three times.
  efference_add_test(NAME test_train_slow SOURCES ds1_learning_test.cpp LIBS efference_train
                     LABELS slow)
  add_dependencies(test_train_slow efference)
  # Not a test: prints the main output's pre-activation while training (VARIANTS.md).
  add_executable(output_probe output_probe.cpp)
  target_link_libraries(output_probe PRIVATE efference_train efference_hdf5)
endif()
