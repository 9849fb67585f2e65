efference_add_test(NAME test_config SOURCES config_test.cpp LIBS efference_config)
