# walk: the step-to-step transition (the impact map at touchdown and the relabelling into the other
# support phase) and the ground contact during a phase (the stance foot's reaction force, how far
# the biped reaches below the ground).
add_library(bipedlqr_walk STATIC impact.cpp ground_contact.cpp)
target_link_libraries(bipedlqr_walk PUBLIC bipedlqr_model)
