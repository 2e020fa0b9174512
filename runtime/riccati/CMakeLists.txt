# bipedlqr_riccati: CARE by Schur methods (Hamiltonian, extended pencil), Newton–Kleinman
# refinement, Lyapunov solver, long-double residual, the LQR API and the coupled Riccati equations of
# a Markov jump linear system; the DARE by the Schur method on its extended symplectic pencil with
# Newton (Hewer) refinement (dare*.cpp, listed in runtime/riccati/dare_solver_impl.h).
# The CARE solver is one file per mechanism (runtime/riccati/care_solver_impl.h lists them).
add_library(bipedlqr_riccati STATIC
  care.cpp
  care_balance.cpp
  care_hamiltonian.cpp
  care_lu_rcond.cpp
  care_pencil.cpp
  care_refine.cpp
  care_spectrum.cpp
  care_residual.cpp
  coupled_care.cpp
  dare.cpp
  dare_pencil.cpp
  dare_refine.cpp
  dare_residual.cpp
  lqr.cpp
  lyapunov.cpp)
target_link_libraries(bipedlqr_riccati PUBLIC bipedlqr_common PRIVATE LAPACKE::LAPACKE)
# The long-double residual is O(n³) scalar code that runs up to four times per solve; at -O0 it
# dominates Debug (and sanitizer) test times, so it is always optimized.
set_source_files_properties(care_residual.cpp dare_residual.cpp PROPERTIES COMPILE_OPTIONS "$<$<CONFIG:Debug>:-O2>")
