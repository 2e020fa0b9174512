# Benchmarks: Release builds only; they print figures and ratios, they assert nothing.
foreach(stage generator model riccati gait simulate walk tune gait_design fault tvlqr python)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${stage}/CMakeLists.txt")
    add_subdirectory(${stage})
  endif()
endforeach()
