efference_add_test(NAME test_sim SOURCES world_test.cpp
                   LIBS efference_sim efference_render efference_config OpenMP::OpenMP_CXX
                        PkgConfig::ODE)
