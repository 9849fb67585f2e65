# Generates a small DS1 with the generator library (small_ds1.hpp), then attenuates and
# detects on it, on both detection paths.
efference_add_test(NAME test_attenuate SOURCES epoch_detector_test.cpp board_crops_test.cpp crop_answers_test.cpp soft_blend_test.cpp
                   detection_stage_test.cpp condition_masks_test.cpp schedule_test.cpp
                   LIBS efference_attenuate efference_generate LABELS unit)
# `efference train` with a [detect] table through the binary.
efference_add_test(NAME test_attenuate_cli SOURCES train_detect_cli_test.cpp
                   LIBS efference_core LABELS unit)
add_dependencies(test_attenuate_cli efference)
# The marker census on rendered background frames.
efference_add_test(NAME test_census SOURCES census_test.cpp
                   LIBS efference_attenuate efference_render efference_sim LABELS unit)
