find_program(RSVG_CONVERT rsvg-convert)
if(NOT RSVG_CONVERT)
  set(RSVG_CONVERT "rsvg-convert-not-found-install-librsvg2-bin")
endif()
add_executable(test_cli test_cli.cpp)
target_link_libraries(test_cli PRIVATE bipedlqr_doctest_main bipedlqr_preset nlohmann_json::nlohmann_json)
add_dependencies(test_cli bipedlqr)
target_compile_definitions(test_cli PRIVATE BIPEDLQR_EXE="$<TARGET_FILE:bipedlqr>" WORK_DIR="${CMAKE_CURRENT_BINARY_DIR}/work"
  RSVG_CONVERT="${RSVG_CONVERT}" BIPEDLQR_CAREX_DIR="${BIPEDLQR_CAREX_DIR}"
  GAIT_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/gait/data")
add_test(NAME cli COMMAND test_cli)

# --model-file and --model-lib: link tables built into cached model libraries at run time, and a
# model library built by bipedlqr_add_model_library from the compiled-in five-link walker's kernels.
bipedlqr_add_model_library(five_link_walker_library KERNELS bipedlqr_kernels_five_link_walker)
add_executable(test_model_file test_model_file.cpp)
target_link_libraries(test_model_file PRIVATE bipedlqr_doctest_main nlohmann_json::nlohmann_json)
add_dependencies(test_model_file bipedlqr bipedgen five_link_walker_library)
target_compile_definitions(test_model_file PRIVATE BIPEDLQR_EXE="$<TARGET_FILE:bipedlqr>"
  WORK_DIR="${CMAKE_CURRENT_BINARY_DIR}/work-model-file" MODELS_DIR="${PROJECT_SOURCE_DIR}/models"
  GAIT_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/gait/data"
  WALKER_LIBRARY="$<TARGET_FILE:five_link_walker_library>")
add_test(NAME cli.model_file COMMAND test_model_file)
# Compiles two models (tens of seconds): started early so that the rest of the suite runs beside it.
set_tests_properties(cli.model_file PROPERTIES COST 1000 TIMEOUT 900)

# bipedlqr walk.
add_executable(test_walk_cli test_walk_cli.cpp)
target_link_libraries(test_walk_cli PRIVATE bipedlqr_doctest_main bipedlqr_common nlohmann_json::nlohmann_json)
add_dependencies(test_walk_cli bipedlqr)
target_compile_definitions(test_walk_cli PRIVATE BIPEDLQR_EXE="$<TARGET_FILE:bipedlqr>"
  WORK_DIR="${CMAKE_CURRENT_BINARY_DIR}/work-walk")
add_test(NAME cli.walk COMMAND test_walk_cli)

# bipedlqr gait design.
add_executable(test_gait_design_cli test_gait_design_cli.cpp)
target_link_libraries(test_gait_design_cli PRIVATE bipedlqr_doctest_main bipedlqr_common nlohmann_json::nlohmann_json)
add_dependencies(test_gait_design_cli bipedlqr)
target_compile_definitions(test_gait_design_cli PRIVATE BIPEDLQR_EXE="$<TARGET_FILE:bipedlqr>"
  WORK_DIR="${CMAKE_CURRENT_BINARY_DIR}/work-gait-design")
add_test(NAME cli.gait_design COMMAND test_gait_design_cli)

# bipedlqr walk --fault --strategy and bipedlqr faults.
add_executable(test_faults_cli test_faults_cli.cpp)
target_link_libraries(test_faults_cli PRIVATE bipedlqr_doctest_main bipedlqr_common nlohmann_json::nlohmann_json)
add_dependencies(test_faults_cli bipedlqr)
target_compile_definitions(test_faults_cli PRIVATE BIPEDLQR_EXE="$<TARGET_FILE:bipedlqr>"
  WORK_DIR="${CMAKE_CURRENT_BINARY_DIR}/work-faults" GAIT_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/gait/data")
add_test(NAME cli.faults COMMAND test_faults_cli)

# faults --shard and merge.
add_executable(test_faults_shard_cli test_faults_shard_cli.cpp)
target_link_libraries(test_faults_shard_cli PRIVATE bipedlqr_doctest_main bipedlqr_common nlohmann_json::nlohmann_json)
add_dependencies(test_faults_shard_cli bipedlqr)
target_compile_definitions(test_faults_shard_cli PRIVATE BIPEDLQR_EXE="$<TARGET_FILE:bipedlqr>"
  WORK_DIR="${CMAKE_CURRENT_BINARY_DIR}/work-faults-shard")
add_test(NAME cli.faults_shard COMMAND test_faults_shard_cli)

# sweep and tune --shard, and merge of their shards.
add_executable(test_sweep_tune_shard_cli test_sweep_tune_shard_cli.cpp)
target_link_libraries(test_sweep_tune_shard_cli PRIVATE bipedlqr_doctest_main bipedlqr_common
  nlohmann_json::nlohmann_json)
add_dependencies(test_sweep_tune_shard_cli bipedlqr)
target_compile_definitions(test_sweep_tune_shard_cli PRIVATE BIPEDLQR_EXE="$<TARGET_FILE:bipedlqr>"
  WORK_DIR="${CMAKE_CURRENT_BINARY_DIR}/work-sweep-tune-shard")
add_test(NAME cli.sweep_tune_shard COMMAND test_sweep_tune_shard_cli)

# bipedlqr tvlqr and simulate --controller tvlqr.
add_executable(test_tvlqr_cli test_tvlqr_cli.cpp)
target_link_libraries(test_tvlqr_cli PRIVATE bipedlqr_doctest_main bipedlqr_common nlohmann_json::nlohmann_json)
add_dependencies(test_tvlqr_cli bipedlqr)
target_compile_definitions(test_tvlqr_cli PRIVATE BIPEDLQR_EXE="$<TARGET_FILE:bipedlqr>"
  WORK_DIR="${CMAKE_CURRENT_BINARY_DIR}/work-tvlqr" GAIT_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/gait/data")
add_test(NAME cli.tvlqr COMMAND test_tvlqr_cli)

# bipedlqr dare, against the library's solve_dare.
add_executable(test_dare_cli test_dare_cli.cpp)
target_link_libraries(test_dare_cli PRIVATE bipedlqr_doctest_main bipedlqr_riccati nlohmann_json::nlohmann_json)
add_dependencies(test_dare_cli bipedlqr)
target_compile_definitions(test_dare_cli PRIVATE BIPEDLQR_EXE="$<TARGET_FILE:bipedlqr>"
  WORK_DIR="${CMAKE_CURRENT_BINARY_DIR}/work-dare")
add_test(NAME cli.dare COMMAND test_dare_cli)
set_tests_properties(cli.dare PROPERTIES ENVIRONMENT "OPENBLAS_NUM_THREADS=1")

# faults --checkpoint and --resume.
add_executable(test_faults_resume_cli test_faults_resume_cli.cpp)
target_link_libraries(test_faults_resume_cli PRIVATE bipedlqr_doctest_main bipedlqr_common nlohmann_json::nlohmann_json)
add_dependencies(test_faults_resume_cli bipedlqr)
target_compile_definitions(test_faults_resume_cli PRIVATE BIPEDLQR_EXE="$<TARGET_FILE:bipedlqr>"
  WORK_DIR="${CMAKE_CURRENT_BINARY_DIR}/work-faults-resume")
add_test(NAME cli.faults_resume COMMAND test_faults_resume_cli)

# faults, sweep and tune --mpi under mpirun, on loopback and shared memory only (the container's
# Open MPI needs its single-copy mechanism off).
if(BIPEDLQR_MPI)
  add_executable(test_mpi_cli test_mpi_cli.cpp)
  target_link_libraries(test_mpi_cli PRIVATE bipedlqr_doctest_main bipedlqr_common nlohmann_json::nlohmann_json)
  add_dependencies(test_mpi_cli bipedlqr)
  target_compile_definitions(test_mpi_cli PRIVATE BIPEDLQR_EXE="$<TARGET_FILE:bipedlqr>" MPIEXEC="${MPIEXEC_EXECUTABLE}"
    WORK_DIR="${CMAKE_CURRENT_BINARY_DIR}/work-mpi")
  add_test(NAME cli.mpi COMMAND test_mpi_cli)
  set_tests_properties(cli.mpi PROPERTIES ENVIRONMENT
    "OMPI_MCA_btl=self,vader,tcp;OMPI_MCA_btl_tcp_if_include=lo;OMPI_MCA_oob_tcp_if_include=lo;OMPI_MCA_btl_vader_single_copy_mechanism=none;OMPI_MCA_rmaps_base_oversubscribe=1;OPENBLAS_NUM_THREADS=1"
    TIMEOUT 600)
endif()
