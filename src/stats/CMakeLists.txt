add_library(efference_stats scale.cpp trimmed.cpp t1way.cpp f_dist.cpp pairwise.cpp p_adjust.cpp smm.cpp
            smm_table.cpp groups_csv.cpp format.cpp)
target_link_libraries(efference_stats PUBLIC efference_core Boost::headers)
