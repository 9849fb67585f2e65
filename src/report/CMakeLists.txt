add_library(efference_report metrics_csv.cpp analyse.cpp tables.cpp)
target_link_libraries(efference_report PUBLIC efference_stats efference_core)
