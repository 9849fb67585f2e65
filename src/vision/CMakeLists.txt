add_library(efference_vision farneback.cpp attenuate.cpp)
target_link_libraries(efference_vision PUBLIC efference_core efference_robot PRIVATE ${OpenCV_LIBS})
target_include_directories(efference_vision SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
