# Sensory attenuation and marker detection on a run's test set (the paper's detection
# measure), used after every epoch.
add_library(efference_attenuate census.cpp conditions.cpp detection_images.cpp epoch_detector.cpp
            board_crops.cpp crop_answers.cpp sparse_mask.cpp crop_pass.cpp soft_blend.cpp soft_pass.cpp
            detection_stage.cpp condition_masks.cpp schedule.cpp bench.cpp bench_format.cpp)
target_link_libraries(efference_attenuate PUBLIC efference_train efference_nn efference_data
                      efference_vision efference_markers PRIVATE efference_poisson)
