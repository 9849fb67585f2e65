cmake_minimum_required(VERSION 3.25)
project(efference VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Eigen is about 3x slower without a real vector ISA; clusters with mixed nodes pick a
# portable level such as x86-64-v3 instead of native.
set(EFFERENCE_ISA "native" CACHE STRING "Target ISA passed to -march (native, x86-64-v3, ...)")
option(EFFERENCE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(EFFERENCE_WERROR "Treat warnings as errors" ON)

add_compile_options(-Wall -Wextra -march=${EFFERENCE_ISA})
# Without AVX-512 (x86-64-v3), GCC warns that the kernels' 64-byte vector arguments change
# the calling convention; every build compiles all of them with one ISA, so no call crosses
# two conventions.
add_compile_options(-Wno-psabi)
if(EFFERENCE_WERROR)
  add_compile_options(-Werror)
endif()
# -O3, never -Ofast: fast-math changes results across builds and produced NaNs in llm.c.
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
set(CMAKE_C_FLAGS_RELEASE "-O3 -DNDEBUG")
if(EFFERENCE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

include(cmake/Dependencies.cmake)
include(cmake/Version.cmake)

enable_testing()
include(GoogleTest)
include(cmake/Testing.cmake)

# One library target per module, in dependency order; tests/<module>/ mirrors src/<module>/.
# flow is no pipeline stage: `bench flow` compares its variational flow with Farneback;
# poisson holds the sparse solver under it and the Poisson blend of the soft attenuation.
set(EFFERENCE_MODULES core config robot scene sim render markers vision data generate nn metrics
    train attenuate experiment stats report poisson flow floweval)
foreach(m IN LISTS EFFERENCE_MODULES)
  add_subdirectory(src/${m})
endforeach()
add_subdirectory(src/cli)
foreach(m IN LISTS EFFERENCE_MODULES ITEMS cli slurm)
  if(NOT m STREQUAL "scene")  # header only, nothing to test
    add_subdirectory(tests/${m})
  endif()
endforeach()
