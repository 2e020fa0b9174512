# doctest suites, one executable per stage, registered with ctest.
include(doctest)
add_library(bipedlqr_doctest_main STATIC doctest_main.cpp)
target_link_libraries(bipedlqr_doctest_main PUBLIC doctest::doctest)

foreach(stage common generator riccati gait linearize simulate report control experiment tune cli)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${stage}/CMakeLists.txt")
    add_subdirectory(${stage})
  endif()
endforeach()
