# walk: the step-to-step transition (the impact map at touchdown and the relabelling into the other
# support phase).
add_library(bipedlqr_walk STATIC impact.cpp)
target_link_libraries(bipedlqr_walk PUBLIC bipedlqr_model)
