find_package(SUNDIALS REQUIRED COMPONENTS cvode nvecserial sunmatrixdense sunlinsoldense)
add_library(bipedlqr_simulate STATIC integrator.cpp ground_model.cpp simulate.cpp)
target_link_libraries(bipedlqr_simulate PUBLIC bipedlqr_model bipedlqr_gait bipedlqr_metrics
  PRIVATE SUNDIALS::cvode_shared SUNDIALS::nvecserial_shared SUNDIALS::sunmatrixdense_shared SUNDIALS::sunlinsoldense_shared)
