# The command line's contract: help, exit codes for unknown commands and options.
add_test(NAME cli.help COMMAND efference --help)
set_tests_properties(cli.help PROPERTIES LABELS unit PASS_REGULAR_EXPRESSION "commands:")
add_test(NAME cli.version COMMAND efference version)
set_tests_properties(cli.version PROPERTIES LABELS unit PASS_REGULAR_EXPRESSION "efference [0-9]+\\.[0-9]+\\.[0-9]+\\+")
add_test(NAME cli.unknown_command COMMAND efference no-such-command)
set_tests_properties(cli.unknown_command PROPERTIES LABELS unit WILL_FAIL TRUE)
add_test(NAME cli.unknown_option COMMAND efference version --bogus)
set_tests_properties(cli.unknown_option PROPERTIES LABELS unit WILL_FAIL TRUE)
# Exit code 2 and a message that names the option.
efference_usage_error_test(NAME cli.unknown_option_message ARGS "version --bogus"
                           EXPECT "unknown option --bogus")

# bench train --cpus: binds the process (the JSON says where), and a bad list is a usage
# error that quotes it.
add_test(NAME cli.bench_cpus COMMAND sh -c
  "$<TARGET_FILE:efference> bench train --cpus 0 --samples 32 --warmup 0 --format json | grep -q '\"cpus\":\\[0\\]'")
set_tests_properties(cli.bench_cpus PROPERTIES LABELS unit)
efference_usage_error_test(NAME cli.bench_cpus_message ARGS "bench train --cpus 0,x"
                           EXPECT "got '0,x'")

# Every tracked C++ file is formatted with the repository's .clang-format.
add_test(NAME format.clang_format COMMAND bash ${PROJECT_SOURCE_DIR}/cmake/check_format.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(format.clang_format PROPERTIES LABELS unit)
# clang-tidy with the repository's .clang-tidy finds nothing in src/ (this build's compile
# commands). Label lint; noasan, since the sanitizer build would only repeat it.
add_test(NAME lint.clang_tidy
  COMMAND bash ${PROJECT_SOURCE_DIR}/cmake/check_tidy.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR})
set_tests_properties(lint.clang_tidy PROPERTIES LABELS "lint;noasan" TIMEOUT 1200)
