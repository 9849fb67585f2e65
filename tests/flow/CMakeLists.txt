efference_add_test(NAME test_flow
                   SOURCES variational_flow_test.cpp
                   LIBS efference_flow OpenMP::OpenMP_CXX LABELS unit)

# `efference bench flow`: a bad --format is a usage error (exit 2) naming the option; the
# JSON keys are checked on a full run (a minute, the 320x240 variational frames: slow).
efference_usage_error_test(NAME flow.bench_bad_format ARGS "bench flow --format xml"
                           EXPECT "--format")
add_test(NAME flow.bench_json COMMAND sh -c
  "out=$($<TARGET_FILE:efference> bench flow --seconds 0 --format json) || exit 1; for k in '\"bench\":\"flow\"' '\"width\":320,\"height\":240,\"estimator\":\"variational\"' '\"width\":32,\"height\":32,\"estimator\":\"farneback\"' '\"frames_per_s\"'; do echo \"$out\" | grep -qF \"$k\" || { echo \"missing $k in $out\"; exit 1; }; done")
set_tests_properties(flow.bench_json PROPERTIES LABELS slow)
