add_library(efference_report analyse.cpp tables.cpp plot.cpp figures.cpp
            paper_numbers.cpp paper_check.cpp ours.cpp cells.cpp compare.cpp compare_format.cpp
            findings.cpp findings_qualitative.cpp findings_format.cpp paper_figures.cpp
            output_set.cpp sequence_frames.cpp sequence.cpp html_report.cpp run_record.cpp
            sweep_compare.cpp)
target_link_libraries(efference_report PUBLIC efference_metrics efference_stats efference_core
                      efference_markers
                      PRIVATE efference_config efference_train efference_nn efference_data
                      efference_vision ${OpenCV_LIBS})
target_include_directories(efference_report SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
# `efference compare` and `efference sequence` draw with this script of the source tree.
set_source_files_properties(paper_figures.cpp PROPERTIES COMPILE_DEFINITIONS
  EFFERENCE_FIGURES_SCRIPT="${PROJECT_SOURCE_DIR}/analysis/figures.py")
set_source_files_properties(sweep_compare.cpp PROPERTIES COMPILE_DEFINITIONS
  EFFERENCE_ROBUSTNESS_SCRIPT="${PROJECT_SOURCE_DIR}/analysis/robustness.py")
