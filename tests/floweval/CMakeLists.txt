efference_add_test(NAME test_floweval SOURCES flow_eval_test.cpp
                   LIBS efference_floweval efference_generate efference_config LABELS unit)
# Runs the efference binary (EFFERENCE_BINARY): bad input exits 2, --help, the JSON report.
efference_add_test(NAME test_floweval_cli SOURCES cli_test.cpp
                   LIBS efference_core nlohmann_json::nlohmann_json LABELS unit)
add_dependencies(test_floweval_cli efference)
