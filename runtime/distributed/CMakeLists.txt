#bipedlqr_distributed : a study's items handed out over MPI (built where MPI is found).
add_library(bipedlqr_distributed STATIC mpi_session.cpp work_farm.cpp farm_rounds.cpp)
    target_link_libraries(bipedlqr_distributed PUBLIC bipedlqr_common MPI::MPI_CXX)
