# The git revision is read at build time (not configure time) so every output file names
# the code that wrote it, with "-dirty" when the tree had uncommitted changes.
add_custom_target(efference_version_header
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR} -DOUT=${CMAKE_BINARY_DIR}/generated/efference_git.hpp
          -DVERSION=${PROJECT_VERSION} -P ${CMAKE_SOURCE_DIR}/cmake/WriteGitHeader.cmake
  BYPRODUCTS ${CMAKE_BINARY_DIR}/generated/efference_git.hpp
  COMMENT "git revision")
