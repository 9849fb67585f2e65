add_library(efference_report metrics_csv.cpp analyse.cpp tables.cpp plot.cpp figures.cpp
            output_set.cpp)
target_link_libraries(efference_report PUBLIC efference_stats efference_core PRIVATE ${OpenCV_LIBS})
target_include_directories(efference_report SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
