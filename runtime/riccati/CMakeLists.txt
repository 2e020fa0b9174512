# bipedlqr_riccati: CARE by Schur methods (Hamiltonian, extended pencil), Newton–Kleinman
# refinement, Lyapunov solver, long-double residual, and the LQR API.
add_library(bipedlqr_riccati STATIC
  care.cpp
  care_residual.cpp
  lqr.cpp
  lyapunov.cpp)
target_link_libraries(bipedlqr_riccati PUBLIC bipedlqr_common PRIVATE LAPACKE::LAPACKE)
# The long-double residual is O(n³) scalar code that runs up to four times per solve; at -O0 it
# dominates Debug (and sanitizer) test times, so it is always optimized.
set_source_files_properties(care_residual.cpp PROPERTIES COMPILE_OPTIONS "$<$<CONFIG:Debug>:-O2>")
