# bipedlqr_plot: SVG written by the runtime itself, no plotting dependency: line plots, stick figures, walk
# strips and animations, heat maps.
add_library(bipedlqr_plot STATIC
  svg.cpp
  line_plot.cpp
  stick_figure.cpp
  walk_figure.cpp
  heat_map.cpp)
target_link_libraries(bipedlqr_plot PUBLIC bipedlqr_common)
