# doctest suites, one executable per stage, registered with ctest.
include(doctest)
add_library(bipedlqr_doctest_main STATIC doctest_main.cpp)
target_link_libraries(bipedlqr_doctest_main PUBLIC doctest::doctest)

foreach(stage generator riccati gait linearize simulate report tune cli)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${stage}/CMakeLists.txt")
    add_subdirectory(${stage})
  endif()
endforeach()
