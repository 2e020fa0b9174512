# The work farm under mpiexec: 3 ranks on 2 cores (oversubscribed), loopback and shared memory only.
add_executable(test_work_farm test_work_farm.cpp)
target_link_libraries(test_work_farm PRIVATE bipedlqr_distributed doctest::doctest)
add_test(NAME distributed.work_farm COMMAND ${MPIEXEC_EXECUTABLE} --oversubscribe -np 3 $<TARGET_FILE:test_work_farm>)
set_tests_properties(distributed.work_farm PROPERTIES TIMEOUT 120 ENVIRONMENT
  "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_btl=self,vader,tcp;OMPI_MCA_btl_tcp_if_include=lo;OMPI_MCA_oob_tcp_if_include=lo;OMPI_MCA_btl_vader_single_copy_mechanism=none")
