efference_add_test(NAME test_stats
  SOURCES oracle_cases.cpp oracle_test.cpp smm_test.cpp stats_test.cpp
          csv_test.cpp scale_and_size_test.cpp
  LIBS efference_stats nlohmann_json::nlohmann_json)
# A timing (lincon on 100 groups): in the default run, kept out of the sanitizer suite,
# which excludes "bench". (One label: efference_add_test passes a second one on as a
# property name.)
efference_add_test(NAME test_stats_bench SOURCES lincon_bench_test.cpp LIBS efference_stats
  LABELS bench)
# The command line end to end; needs the efference executable (it links every module).
efference_add_test(NAME test_stats_cli SOURCES oracle_cases.cpp cli_test.cpp
  LIBS efference_stats nlohmann_json::nlohmann_json LABELS unit cli)
add_dependencies(test_stats_cli efference)
