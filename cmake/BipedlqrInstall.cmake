# cmake --install: the two programs, the CMake package (bipedlqrConfig.cmake, its version file, the
# exported bipedlqr::bipedgen and BipedlqrGenerate.cmake), the C++ runtime (its static libraries, the
# compiled-in models' kernels, the headers, exported as bipedlqr::runtime and one target per stage,
# with copies of FindLAPACKE.cmake and FindSuiteSparseLDL.cmake for their dependencies) and the licence; cpack -G DEB packs the same.
# BIPEDLQR_INSTALL_INCLUDEDIR comes from the top CMakeLists.txt.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(BIPEDLQR_INSTALL_CMAKEDIR "${CMAKE_INSTALL_LIBDIR}/cmake/bipedlqr")
install(TARGETS bipedgen EXPORT bipedlqrTargets RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}")
install(TARGETS bipedlqr RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}")
install(EXPORT bipedlqrTargets NAMESPACE bipedlqr:: DESTINATION "${BIPEDLQR_INSTALL_CMAKEDIR}")

# The runtime: bipedlqr::<stage> for each stage library, bipedlqr::common (the include directory and
# Eigen), bipedlqr::model (the registry of the compiled models, with their kernels
# bipedlqr::kernels_<model>) and bipedlqr::runtime, all of them. In a separate export file that
# bipedlqrConfig.cmake includes only when the runtime's dependencies are found.
set(_runtime_stages riccati gait metrics plot linearize simulate walk report control experiment preset tune gait_design
  fault tvlqr)
set(_runtime_targets bipedlqr_common bipedlqr_model bipedlqr_model_loader bipedlqr_runtime)
foreach(stage IN LISTS _runtime_stages)
  list(APPEND _runtime_targets bipedlqr_${stage})
endforeach()
foreach(target IN LISTS _runtime_targets)
  string(REGEX REPLACE "^bipedlqr_" "" name "${target}")
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${name})
endforeach()
if(BIPEDLQR_SANITIZE)
  # Instrumented libraries need the sanitizers' run-time libraries in whatever links them, and the
  # same flags in whatever includes their headers: Eigen allocates by its own aligned malloc under
  # AddressSanitizer (__SANITIZE_ADDRESS__) and by plain malloc otherwise, so a matrix made in an
  # instrumented library and freed in uninstrumented code is a bad free.
  target_compile_options(bipedlqr_common INTERFACE "$<INSTALL_INTERFACE:-fsanitize=address,undefined>")
  target_link_options(bipedlqr_common INTERFACE "$<INSTALL_INTERFACE:-fsanitize=address,undefined>")
endif()
foreach(target IN LISTS BIPEDLQR_MODEL_TARGETS)
  # The model's headers: <prefix>/include/bipedlqr/<model>/{registry,variant_registry,<variant>}.h.
  get_target_property(dir ${target} BIPEDLQR_OUTPUT_DIR)
  get_target_property(variants ${target} BIPEDLQR_VARIANTS)
  get_filename_component(model "${dir}" NAME)
  set(headers "${dir}/registry.h" "${dir}/variant_registry.h" "${dir}/sin_cos.h")
  foreach(v IN LISTS variants)
    list(APPEND headers "${dir}/${v}.h")
  endforeach()
  install(FILES ${headers} DESTINATION "${BIPEDLQR_INSTALL_INCLUDEDIR}/${model}")
  target_include_directories(${target} INTERFACE "$<INSTALL_INTERFACE:${BIPEDLQR_INSTALL_INCLUDEDIR}>")
  string(REGEX REPLACE "^bipedlqr_" "" name "${target}")
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${name})
  list(APPEND _runtime_targets ${target})
endforeach()
install(TARGETS ${_runtime_targets} EXPORT bipedlqrRuntimeTargets
  ARCHIVE DESTINATION "${CMAKE_INSTALL_LIBDIR}")
install(EXPORT bipedlqrRuntimeTargets NAMESPACE bipedlqr:: DESTINATION "${BIPEDLQR_INSTALL_CMAKEDIR}")
# Every runtime header, at the path the sources include it by: "runtime/<stage>/<file>.h".
install(DIRECTORY "${PROJECT_SOURCE_DIR}/runtime/" DESTINATION "${BIPEDLQR_INSTALL_INCLUDEDIR}/runtime"
  FILES_MATCHING PATTERN "*.h")

configure_package_config_file("${PROJECT_SOURCE_DIR}/cmake/bipedlqrConfig.cmake.in"
  "${PROJECT_BINARY_DIR}/bipedlqrConfig.cmake" INSTALL_DESTINATION "${BIPEDLQR_INSTALL_CMAKEDIR}")
# 0.x: a minor version may change the generated code's interface, so 0.2 accepts 0.2.* only.
write_basic_package_version_file("${PROJECT_BINARY_DIR}/bipedlqrConfigVersion.cmake"
  VERSION "${PROJECT_VERSION}" COMPATIBILITY SameMinorVersion)
install(FILES "${PROJECT_BINARY_DIR}/bipedlqrConfig.cmake" "${PROJECT_BINARY_DIR}/bipedlqrConfigVersion.cmake"
  "${PROJECT_SOURCE_DIR}/cmake/BipedlqrGenerate.cmake" DESTINATION "${BIPEDLQR_INSTALL_CMAKEDIR}")
# In a directory of its own: the config file puts it on CMAKE_MODULE_PATH only while it looks for
# the runtime's dependencies, so that the user's own find_package(LAPACKE) is not redirected.
install(FILES "${PROJECT_SOURCE_DIR}/cmake/FindLAPACKE.cmake" "${PROJECT_SOURCE_DIR}/cmake/FindSuiteSparseLDL.cmake" DESTINATION "${BIPEDLQR_INSTALL_CMAKEDIR}/modules")
install(FILES "${PROJECT_SOURCE_DIR}/LICENSE" "${PROJECT_SOURCE_DIR}/README.md"
  DESTINATION "${CMAKE_INSTALL_DOCDIR}")

set(CPACK_PACKAGE_NAME bipedlqr)
set(CPACK_PACKAGE_VENDOR "the bipedlqr authors")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
set(CPACK_RESOURCE_FILE_LICENSE "${PROJECT_SOURCE_DIR}/LICENSE")
set(CPACK_GENERATOR DEB)
set(CPACK_DEBIAN_PACKAGE_MAINTAINER "the bipedlqr authors")
set(CPACK_DEBIAN_PACKAGE_SECTION devel)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
# The programs' shared-library dependencies (LAPACKE, OpenBLAS, NLopt, SUNDIALS, toml++) from
# dpkg-shlibdeps, and cmake, which the generate function runs in.
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "cmake (>= 3.20)")
# What a program linking bipedlqr::runtime compiles and links against; the kernels alone need none.
set(CPACK_DEBIAN_PACKAGE_SUGGESTS
  "libeigen3-dev (>= 3.4), liblapacke-dev, libopenblas-dev, libnlopt-cxx-dev, libsundials-dev, libtomlplusplus-dev, nlohmann-json3-dev")
include(CPack)
