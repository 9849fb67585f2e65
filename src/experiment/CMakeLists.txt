# `efference run`: an experiment job end to end (datasets, training with detection after
# every epoch, the paper's statistics).
add_library(efference_experiment job.cpp runner.cpp train_stage.cpp as_run.cpp redetect.cpp
            sweep.cpp sweep_runner.cpp)
target_link_libraries(efference_experiment PUBLIC efference_generate efference_train
                      efference_attenuate efference_report efference_data)
