# efference_add_test(NAME test_x SOURCES a.cpp b.cpp LIBS efference_x LABELS unit [gradcheck ...])
# One GoogleTest binary per module; every test case becomes a ctest test carrying the
# labels. The default run excludes the label "slow" (CI runs that default).
function(efference_add_test)
  cmake_parse_arguments(T "" "NAME" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  target_include_directories(${T_NAME} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(${T_NAME} PRIVATE
    EFFERENCE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    EFFERENCE_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared"
    EFFERENCE_BINARY="${CMAKE_BINARY_DIR}/efference")
  if(NOT T_LABELS)
    set(T_LABELS unit)
  endif()
  gtest_discover_tests(${T_NAME} PROPERTIES LABELS "${T_LABELS}" DISCOVERY_TIMEOUT 60)
endfunction()

# efference_usage_error_test(NAME n ARGS "bench flow --format xml" EXPECT "--format")
# The command line's contract for bad input: `efference ARGS` exits 2 and its message
# contains EXPECT (a fixed string). PASS_REGULAR_EXPRESSION would ignore the exit code, so
# the shell checks both.
function(efference_usage_error_test)
  cmake_parse_arguments(T "" "NAME;ARGS;EXPECT" "" ${ARGN})
  add_test(NAME ${T_NAME} COMMAND sh -c
    "out=$($<TARGET_FILE:efference> ${T_ARGS} 2>&1); rc=$?; echo \"$out\" | grep -qF -- \"${T_EXPECT}\" && test $rc -eq 2")
  set_tests_properties(${T_NAME} PROPERTIES LABELS unit)
endfunction()
