# The Python module: bipedlqr._core (pybind11) inside the pure-Python package bipedlqr/, assembled in
# the build tree at ${CMAKE_BINARY_DIR}/python (PYTHONPATH=build/python) and installed beside
# Python's own packages.
pybind11_add_module(bipedlqr_python MODULE NO_EXTRAS bindings/module.cpp bindings/keyword_arguments.cpp bindings/bind_models.cpp
  bindings/bind_riccati.cpp bindings/bind_experiment.cpp bindings/bind_studies.cpp)
set_target_properties(bipedlqr_python PROPERTIES OUTPUT_NAME _core
  LIBRARY_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/python/bipedlqr")
target_include_directories(bipedlqr_python PRIVATE "${PROJECT_SOURCE_DIR}")
target_link_libraries(bipedlqr_python PRIVATE bipedlqr_cli)

# The package's Python files, copied next to the module at build time (a change is picked up by the
# next build).
file(GLOB _package_files CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/bipedlqr/*.py")
set(_package_outputs "")
foreach(file IN LISTS _package_files)
  get_filename_component(name "${file}" NAME)
  add_custom_command(OUTPUT "${CMAKE_BINARY_DIR}/python/bipedlqr/${name}"
    COMMAND ${CMAKE_COMMAND} -E copy_if_different "${file}" "${CMAKE_BINARY_DIR}/python/bipedlqr/${name}"
    DEPENDS "${file}" VERBATIM)
  list(APPEND _package_outputs "${CMAKE_BINARY_DIR}/python/bipedlqr/${name}")
endforeach()
add_custom_target(bipedlqr_python_package ALL DEPENDS ${_package_outputs})
add_dependencies(bipedlqr_python bipedlqr_python_package)
# The interpreter the module was built for: scripts/test.sh runs the Python tests with it.
file(WRITE "${CMAKE_BINARY_DIR}/python/interpreter" "${Python_EXECUTABLE}\n")

# Installed under the prefix where the interpreter looks for packages of that prefix (Debian's
# /usr/local/lib/python3.X/dist-packages; elsewhere site-packages), unless
# BIPEDLQR_PYTHON_INSTALL_DIR says otherwise; another prefix needs PYTHONPATH.
execute_process(COMMAND "${Python_EXECUTABLE}" -c
  "import sys; print('dist-packages' if any(p.endswith('dist-packages') for p in sys.path) else 'site-packages')"
  OUTPUT_VARIABLE _site_name OUTPUT_STRIP_TRAILING_WHITESPACE)
if(NOT _site_name)
  set(_site_name site-packages)
endif()
set(BIPEDLQR_PYTHON_INSTALL_DIR "lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/${_site_name}" CACHE STRING
  "Where the Python package bipedlqr is installed, under the prefix")
# Its own component: `cmake --install build --component python` installs the package alone.
install(TARGETS bipedlqr_python LIBRARY DESTINATION "${BIPEDLQR_PYTHON_INSTALL_DIR}/bipedlqr" COMPONENT python)
install(FILES ${_package_files} DESTINATION "${BIPEDLQR_PYTHON_INSTALL_DIR}/bipedlqr" COMPONENT python)
