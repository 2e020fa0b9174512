# bipedlqr: the command line.
add_executable(bipedlqr main.cpp)
target_link_libraries(bipedlqr PRIVATE bipedlqr_model CLI11::CLI11 nlohmann_json::nlohmann_json)
