# The fuzz harnesses (scripts/fuzz.sh runs them; README.md, "Fuzzing"). Each is built from the
# sources it exercises and the libraries the release links (toml++'s shared library, so its
# assertions are off as in the release: NDEBUG), never from the whole project.
#   BIPEDLQR_FUZZ=ON (clang): libFuzzer executables fuzz_<name>, with ASan and UBSan.
#   otherwise, with the tests: replay executables fuzz_replay_<name> and a test that runs the seed
#   corpus fuzz/corpus/<name>/ through each harness once (any compiler, and the sanitizer build).
set(_link_table_sources
  "${PROJECT_SOURCE_DIR}/generator/model/link_table.cpp"
  "${PROJECT_SOURCE_DIR}/generator/model/output_names.cpp")
set(_care_input_sources "${PROJECT_SOURCE_DIR}/cli/care_input.cpp")
set(_gait_file_sources
  "${PROJECT_SOURCE_DIR}/runtime/gait/gait_file.cpp"
  "${PROJECT_SOURCE_DIR}/runtime/gait/gait.cpp"
  "${PROJECT_SOURCE_DIR}/runtime/gait/path_polynomial.cpp")

function(bipedlqr_fuzz_harness name)
  cmake_parse_arguments(H "" "" "SOURCES;LIBRARIES" ${ARGN})
  if(BIPEDLQR_FUZZ)
    set(target fuzz_${name})
    add_executable(${target} fuzz_${name}.cpp ${H_SOURCES})
    target_compile_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all
      -fno-omit-frame-pointer)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined)
  else()
    set(target fuzz_replay_${name})
    add_executable(${target} fuzz_${name}.cpp replay_main.cpp ${H_SOURCES})
    add_test(NAME fuzz_replay_${name} COMMAND ${target} "${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name}")
  endif()
  target_include_directories(${target} PRIVATE "${PROJECT_SOURCE_DIR}")
  target_link_libraries(${target} PRIVATE ${H_LIBRARIES})
endfunction()

bipedlqr_fuzz_harness(link_table SOURCES ${_link_table_sources} LIBRARIES tomlplusplus::tomlplusplus)
bipedlqr_fuzz_harness(care_input SOURCES ${_care_input_sources} LIBRARIES Eigen3::Eigen nlohmann_json::nlohmann_json)
bipedlqr_fuzz_harness(gait_file SOURCES ${_gait_file_sources} LIBRARIES Eigen3::Eigen tomlplusplus::tomlplusplus)
