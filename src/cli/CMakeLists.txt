# Each subcommand lives in its own cmd_*.cpp and registers itself.
file(GLOB EFFERENCE_CLI_COMMANDS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
add_executable(efference main.cpp args.cpp ${EFFERENCE_CLI_COMMANDS})
set_target_properties(efference PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
foreach(m IN LISTS EFFERENCE_MODULES)
  target_link_libraries(efference PRIVATE efference_${m})
endforeach()
# The bench commands read and write JSON.
target_link_libraries(efference PRIVATE nlohmann_json::nlohmann_json)
