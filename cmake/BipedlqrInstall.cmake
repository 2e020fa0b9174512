# cmake --install: the two programs, the CMake package (bipedlqrConfig.cmake, its version file, the
# exported bipedlqr::bipedgen and BipedlqrGenerate.cmake) and the licence; cpack -G DEB packs the same.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(BIPEDLQR_INSTALL_CMAKEDIR "${CMAKE_INSTALL_LIBDIR}/cmake/bipedlqr")
install(TARGETS bipedgen EXPORT bipedlqrTargets RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}")
install(TARGETS bipedlqr RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}")
install(EXPORT bipedlqrTargets NAMESPACE bipedlqr:: DESTINATION "${BIPEDLQR_INSTALL_CMAKEDIR}")
configure_package_config_file("${PROJECT_SOURCE_DIR}/cmake/bipedlqrConfig.cmake.in"
  "${PROJECT_BINARY_DIR}/bipedlqrConfig.cmake" INSTALL_DESTINATION "${BIPEDLQR_INSTALL_CMAKEDIR}")
# 0.x: a minor version may change the generated code's interface, so 0.2 accepts 0.2.* only.
write_basic_package_version_file("${PROJECT_BINARY_DIR}/bipedlqrConfigVersion.cmake"
  VERSION "${PROJECT_VERSION}" COMPATIBILITY SameMinorVersion)
install(FILES "${PROJECT_BINARY_DIR}/bipedlqrConfig.cmake" "${PROJECT_BINARY_DIR}/bipedlqrConfigVersion.cmake"
  "${PROJECT_SOURCE_DIR}/cmake/BipedlqrGenerate.cmake" DESTINATION "${BIPEDLQR_INSTALL_CMAKEDIR}")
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
include(CPack)
