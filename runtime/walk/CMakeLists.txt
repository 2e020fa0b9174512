# walk: the step-to-step transition (the impact map at touchdown and the relabelling into the other
# support phase), the stance foot's ground reaction, the walk of many steps and its Poincaré map.
add_library(bipedlqr_walk STATIC impact.cpp ground_contact.cpp walk.cpp poincare.cpp walk_json.cpp walk_figures.cpp)
target_link_libraries(bipedlqr_walk PUBLIC bipedlqr_model bipedlqr_experiment bipedlqr_report bipedlqr_plot)
