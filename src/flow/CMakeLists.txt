# Variational optical flow (Horn-Schunck, coarse to fine) on the poisson module's sparse
# solver, the flow-field type and synthetic motions for its tests.
add_library(efference_flow gray_image.cpp horn_schunck.cpp variational_flow.cpp flow_field.cpp
            synthetic.cpp)
target_link_libraries(efference_flow PUBLIC efference_core efference_poisson)
