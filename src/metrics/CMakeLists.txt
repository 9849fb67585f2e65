# The tidy metrics file: its rows, names and dead-run rule (below train, attenuate, report).
add_library(efference_metrics csv.cpp names.cpp)
target_include_directories(efference_metrics PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(efference_metrics PUBLIC efference_core)
