# bipedgen: the build-time host tool, and its core library (tested in tests/generator).
add_library(bipedgen_core STATIC
  model/link_table.cpp
  model/output_names.cpp
  symbolic/expr.cpp
  symbolic/trig_poly.cpp
  dynamics/support_phase.cpp
  dynamics/relabelling.cpp
  emit/cse_printer.cpp
  emit/trig_table.cpp
  emit/sin_cos_header.cpp
  emit/kernel_model.cpp
  emit/body_frame.cpp
  emit/unrolled_ldlt.cpp
  emit/function_builder.cpp
  emit/function_catalogue.cpp
  emit/newton_euler.cpp
  emit/tree_sums.cpp
  emit/kernel_emitter.cpp
  emit/registry_emitter.cpp)
target_include_directories(bipedgen_core PUBLIC "${PROJECT_SOURCE_DIR}")
find_package(Threads REQUIRED)
target_link_libraries(bipedgen_core PUBLIC tomlplusplus::tomlplusplus Threads::Threads)

add_executable(bipedgen main.cpp output_dir.cpp run_monitor.cpp)
find_package(Threads REQUIRED)
target_link_libraries(bipedgen PRIVATE bipedgen_core CLI11::CLI11 Threads::Threads)
