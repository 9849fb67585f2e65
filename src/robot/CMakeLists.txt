# Header only: the robot's constants, below sim, data, nn and train (no ODE).
add_library(efference_robot INTERFACE)
target_include_directories(efference_robot INTERFACE ${PROJECT_SOURCE_DIR}/src)
