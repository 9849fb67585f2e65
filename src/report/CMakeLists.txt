add_library(efference_report metrics_csv.cpp analyse.cpp tables.cpp plot.cpp figures.cpp
            paper_numbers.cpp paper_check.cpp)
target_link_libraries(efference_report PUBLIC efference_stats efference_core
                      PRIVATE efference_config ${OpenCV_LIBS})
target_include_directories(efference_report SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
