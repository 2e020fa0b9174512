# Finds SuiteSparse's LDL (sparse LDLᵀ factorization; Debian: libsuitesparse-dev).
# Defines the imported target SuiteSparse::LDL.
find_path(SuiteSparseLDL_INCLUDE_DIR suitesparse/ldl.h)
find_library(SuiteSparseLDL_LIBRARY NAMES ldl)
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(SuiteSparseLDL REQUIRED_VARS SuiteSparseLDL_LIBRARY SuiteSparseLDL_INCLUDE_DIR)
if(SuiteSparseLDL_FOUND AND NOT TARGET SuiteSparse::LDL)
  add_library(SuiteSparse::LDL UNKNOWN IMPORTED)
  set_target_properties(SuiteSparse::LDL PROPERTIES
    IMPORTED_LOCATION "${SuiteSparseLDL_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${SuiteSparseLDL_INCLUDE_DIR}")
endif()
mark_as_advanced(SuiteSparseLDL_INCLUDE_DIR SuiteSparseLDL_LIBRARY)
