efference_add_test(NAME test_stats
  SOURCES oracle_cases.cpp oracle_test.cpp smm_test.cpp stats_test.cpp csv_test.cpp
  LIBS efference_stats nlohmann_json::nlohmann_json)
# The command line end to end; needs the efference executable (it links every module).
efference_add_test(NAME test_stats_cli SOURCES oracle_cases.cpp cli_test.cpp
  LIBS efference_stats nlohmann_json::nlohmann_json LABELS unit cli)
add_dependencies(test_stats_cli efference)
