# A downstream project on the installed package (find_package(bipedlqr)) with its own five-link
# walker (my_walker.toml): generates its kernels with bipedlqr_generate_kernels, then designs an
# LQR, simulates a support phase and scores it with the installed runtime (app.cpp); care.cpp uses
# one stage, bipedlqr::riccati, alone. Configure with nothing but -DCMAKE_PREFIX_PATH=<prefix>.
# Driven by run_consumer_runtime.cmake (ctest package.runtime_consumer).
cmake_minimum_required(VERSION 3.20)
project(bipedlqr_runtime_consumer LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
add_compile_options(-Wall -Wextra -Werror)

find_package(bipedlqr 0.2 REQUIRED)  # bipedlqr::runtime: its dependencies are found

# The generator's default variants (each phase's full model, every joint free and locked).
bipedlqr_generate_kernels(my_kernels MODEL ${CMAKE_CURRENT_SOURCE_DIR}/my_walker.toml)
add_executable(app app.cpp)
target_link_libraries(app PRIVATE bipedlqr::runtime my_kernels)
target_compile_definitions(app PRIVATE MY_WALKER_GAIT_FILE="${CMAKE_CURRENT_SOURCE_DIR}/my_walker_gait.toml")

add_executable(care care.cpp)
target_link_libraries(care PRIVATE bipedlqr::riccati)
