# Every dependency comes from Debian 12 packages (scripts/install-deps.sh lists them).
find_package(OpenMP REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(OpenCV REQUIRED COMPONENTS core imgproc video imgcodecs)
find_package(Boost 1.74 REQUIRED)
find_package(GTest REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)
pkg_check_modules(TOMLPP REQUIRED IMPORTED_TARGET tomlplusplus)
pkg_check_modules(APRILTAG REQUIRED IMPORTED_TARGET apriltag)
# Debian's libsuitesparse-dev has no CMake config: cmake/FindSuiteSparse.cmake.
list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_LIST_DIR})
find_package(SuiteSparse 5 REQUIRED COMPONENTS CHOLMOD)

add_library(efference_hdf5 INTERFACE)
target_link_libraries(efference_hdf5 INTERFACE ${HDF5_C_LIBRARIES})
target_include_directories(efference_hdf5 SYSTEM INTERFACE ${HDF5_C_INCLUDE_DIRS})
target_compile_definitions(efference_hdf5 INTERFACE ${HDF5_C_DEFINITIONS})

# The versions every output file records (runtime versions are added where a library
# reports its own, e.g. HDF5).
file(CONFIGURE OUTPUT ${CMAKE_BINARY_DIR}/generated/efference_libs.hpp CONTENT
"#pragma once
#define EFFERENCE_BUILD_LIBRARIES \"eigen ${Eigen3_VERSION}, opencv ${OpenCV_VERSION}, ode ${ODE_VERSION}, apriltag ${APRILTAG_VERSION}, toml++ ${TOMLPP_VERSION}, boost ${Boost_VERSION}\"
")
