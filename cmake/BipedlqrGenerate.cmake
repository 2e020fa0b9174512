# bipedlqr_generate_kernels(<target> MODEL <link-table.toml> [OUTPUT_DIR <dir>] [SINGLE_JOINT_VARIANTS ON|OFF]
#                           [PASSIVE <joint,joint,...> [LOCKED]] [SYMBOLIC_PARAMETERS]
#                           [NAMESPACE <identifier>] [LIBM_TRIG] [LIBRARY_ENTRY])
# bipedlqr_add_model_library(<target> KERNELS <kernels-target>)
# bipedlqr_add_model_library(<target> MODEL <link-table.toml> [any option of bipedlqr_generate_kernels])
#
# Runs bipedgen on a link table at build time and defines <target>, a static library of the emitted
# kernels (one translation unit per variant); its users include "<dir>/<variant>.h" and
# "<dir>/registry.h", <dir> being the last component of OUTPUT_DIR (a relative OUTPUT_DIR is taken
# relative to the current binary directory).
# The variant names are derived at configure time from the table's foot and joint names, the same
# rule bipedgen applies: <foot>_ssp, and with SINGLE_JOINT_VARIANTS (default ON)
# <foot>_ssp_free_<joint> and <foot>_ssp_locked_<joint> for every joint of that support phase.
# PASSIVE emits exactly one extra variant per phase for that passive set (free, or LOCKED).
# NAMESPACE puts the code in bipedlqr::generated::<identifier> instead of the model's name (two
# generations of one link table in one program); LIBM_TRIG makes sin_cos.h call std::sin / std::cos
# for double instead of its inline evaluation (bipedgen --namespace, --libm-trig). LIBRARY_ENTRY also
# writes library_entry.cpp (bipedgen --library-entry), which bipedlqr_add_model_library compiles;
# it is not part of the static library.
#
# bipedlqr_add_model_library defines <target>, a model library: a shared object (a CMake MODULE)
# of a model's kernels with the C entry points that `bipedlqr <command> --model-lib <file>` and
# runtime/model/model_library.h load at run time. KERNELS wraps a target of bipedlqr_generate_kernels
# made with LIBRARY_ENTRY; MODEL generates <target>_kernels first. Only the two entry points are
# exported (the kernels are linked -Bsymbolic, so a program that has a model of the same name
# compiled in keeps its own).
#
# bipedgen is the in-tree target when this file is used from the bipedlqr build, otherwise the
# executable named by BIPEDGEN_EXECUTABLE (cache variable), otherwise the installed package's
# bipedlqr::bipedgen (find_package(bipedlqr), which includes this file).

function(_bipedlqr_read_table model out_feet out_joints)
  file(STRINGS "${model}" lines)
  set(section "")
  set(feet "")
  set(joints "")
  set(ankles "")
  foreach(line IN LISTS lines)
    string(REGEX REPLACE "#.*$" "" line "${line}")
    if(line MATCHES "^[ \t]*\\[\\[([a-z_]+)\\]\\]")
      set(section "${CMAKE_MATCH_1}")
    elseif(line MATCHES "^[ \t]*\\[([a-z_]+)\\]")
      set(section "${CMAKE_MATCH_1}")
    # Names are basic ("...") or literal ('...') TOML strings.
    elseif(section STREQUAL "foot" AND line MATCHES "^[ \t]*name[ \t]*=[ \t]*[\"']([^\"']+)[\"']")
      list(APPEND feet "${CMAKE_MATCH_1}")
    elseif(section STREQUAL "foot" AND line MATCHES "^[ \t]*ankle[ \t]*=[ \t]*[\"']([^\"']+)[\"']")
      list(APPEND ankles "${CMAKE_MATCH_1}")
    elseif(section STREQUAL "link" AND line MATCHES "^[ \t]*joint[ \t]*=[ \t]*[\"']([^\"']+)[\"']")
      list(APPEND joints "${CMAKE_MATCH_1}")
    endif()
  endforeach()
  set(${out_feet} "${feet}" PARENT_SCOPE)
  set(${out_joints} "${joints}" PARENT_SCOPE)
  set(${out_feet}_ankles "${ankles}" PARENT_SCOPE)
endfunction()

function(bipedlqr_generate_kernels target)
  cmake_parse_arguments(ARG "LOCKED;SYMBOLIC_PARAMETERS;LIBM_TRIG;LIBRARY_ENTRY" "MODEL;OUTPUT_DIR;SINGLE_JOINT_VARIANTS;PASSIVE;NAMESPACE" ""
                        ${ARGN})
  if(NOT ARG_MODEL)
    message(FATAL_ERROR "bipedlqr_generate_kernels(${target}): MODEL <link-table.toml> is required")
  endif()
  get_filename_component(model "${ARG_MODEL}" ABSOLUTE)
  if(NOT EXISTS "${model}")
    message(FATAL_ERROR "bipedlqr_generate_kernels(${target}): link table '${model}' does not exist")
  endif()
  if(NOT ARG_OUTPUT_DIR)
    get_filename_component(stem "${model}" NAME_WE)
    set(ARG_OUTPUT_DIR "${CMAKE_CURRENT_BINARY_DIR}/generated/${stem}")
  endif()
  # A relative OUTPUT_DIR is in the build tree (as the custom command's outputs would be).
  get_filename_component(ARG_OUTPUT_DIR "${ARG_OUTPUT_DIR}" ABSOLUTE BASE_DIR "${CMAKE_CURRENT_BINARY_DIR}")
  if(NOT DEFINED ARG_SINGLE_JOINT_VARIANTS)
    set(ARG_SINGLE_JOINT_VARIANTS ON)
  endif()

  if(TARGET bipedgen)
    set(generator "$<TARGET_FILE:bipedgen>")
    set(generator_dep bipedgen)
  elseif(BIPEDGEN_EXECUTABLE)
    set(generator "${BIPEDGEN_EXECUTABLE}")
    set(generator_dep "${BIPEDGEN_EXECUTABLE}")
  elseif(TARGET bipedlqr::bipedgen)
    # The installed package (find_package(bipedlqr)).
    set(generator "$<TARGET_FILE:bipedlqr::bipedgen>")
    set(generator_dep bipedlqr::bipedgen)
  else()
    message(FATAL_ERROR "bipedlqr_generate_kernels(${target}): find_package(bipedlqr), or set BIPEDGEN_EXECUTABLE "
                        "to the bipedgen program")
  endif()

  _bipedlqr_read_table("${model}" feet joints)
  # The variant names come from the table: re-configure when it changes.
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${model}")
  list(LENGTH feet nfeet)
  list(LENGTH feet_ankles nankles)
  if(NOT nfeet EQUAL 2 OR NOT nankles EQUAL 2)
    message(FATAL_ERROR "bipedlqr_generate_kernels(${target}): '${model}' must declare two [[foot]] tables with name and ankle")
  endif()

  set(variants "")
  set(index 0)
  foreach(foot IN LISTS feet)
    list(GET feet_ankles ${index} ankle)
    math(EXPR index "${index} + 1")
    set(phase "${foot}_ssp")
    list(APPEND variants "${phase}")
    if(ARG_SINGLE_JOINT_VARIANTS)
      foreach(kind free locked)
        foreach(joint IN LISTS joints ankle)
          list(APPEND variants "${phase}_${kind}_${joint}")
        endforeach()
      endforeach()
    endif()
    if(ARG_PASSIVE)
      string(REPLACE "," "_" passive_id "${ARG_PASSIVE}")
      if(ARG_LOCKED)
        list(APPEND variants "${phase}_locked_${passive_id}")
      else()
        list(APPEND variants "${phase}_free_${passive_id}")
      endif()
    endif()
  endforeach()
  list(REMOVE_DUPLICATES variants)

  set(outputs "${ARG_OUTPUT_DIR}/registry.h" "${ARG_OUTPUT_DIR}/registry.cpp" "${ARG_OUTPUT_DIR}/variant_registry.h"
              "${ARG_OUTPUT_DIR}/sin_cos.h")
  set(sources "${ARG_OUTPUT_DIR}/registry.cpp")
  foreach(v IN LISTS variants)
    list(APPEND outputs "${ARG_OUTPUT_DIR}/${v}.h" "${ARG_OUTPUT_DIR}/${v}.cpp")
    list(APPEND sources "${ARG_OUTPUT_DIR}/${v}.cpp")
  endforeach()

  list(JOIN variants "," expect_csv)
  # bipedgen checks that it writes exactly the variants named here (configure-time names).
  set(final_args --model "${model}" --out "${ARG_OUTPUT_DIR}" --expect "${expect_csv}")
  if(NOT ARG_SINGLE_JOINT_VARIANTS)
    list(APPEND final_args --no-single-joint-variants)
  endif()
  if(ARG_PASSIVE)
    list(APPEND final_args --passive "${ARG_PASSIVE}")
    if(ARG_LOCKED)
      list(APPEND final_args --locked)
    endif()
  endif()
  if(ARG_SYMBOLIC_PARAMETERS)
    list(APPEND final_args --symbolic-parameters)
  endif()
  if(ARG_NAMESPACE)
    list(APPEND final_args --namespace "${ARG_NAMESPACE}")
  endif()
  if(ARG_LIBM_TRIG)
    list(APPEND final_args --libm-trig)
  endif()
  if(ARG_LIBRARY_ENTRY)
    list(APPEND final_args --library-entry)
    list(APPEND outputs "${ARG_OUTPUT_DIR}/library_entry.cpp")
  endif()

  add_custom_command(
    OUTPUT ${outputs}
    COMMAND ${generator} ${final_args}
    DEPENDS ${generator_dep} "${model}"
    COMMENT "bipedgen: generating kernels for ${model}"
    VERBATIM)
  add_library(${target} STATIC ${sources})
  # Consumers include "<output-dir-name>/<variant>.h" and "<output-dir-name>/registry.h". The build
  # tree's directory only, so that the target can be installed and exported (add an
  # $<INSTALL_INTERFACE:...> directory for the installed headers then, as bipedlqr does for its models).
  get_filename_component(include_root "${ARG_OUTPUT_DIR}" DIRECTORY)
  target_include_directories(${target} PUBLIC "$<BUILD_INTERFACE:${include_root}>")
  target_compile_features(${target} PUBLIC cxx_std_17)
  set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  set_property(TARGET ${target} PROPERTY BIPEDLQR_OUTPUT_DIR "${ARG_OUTPUT_DIR}")
  set_property(TARGET ${target} PROPERTY BIPEDLQR_VARIANTS "${variants}")
  if(ARG_LIBRARY_ENTRY)
    set_property(TARGET ${target} PROPERTY BIPEDLQR_LIBRARY_ENTRY "${ARG_OUTPUT_DIR}/library_entry.cpp")
  endif()
endfunction()

function(bipedlqr_add_model_library target)
  cmake_parse_arguments(ARG "" "KERNELS;MODEL" "" ${ARGN})
  if(ARG_KERNELS AND ARG_MODEL)
    message(FATAL_ERROR "bipedlqr_add_model_library(${target}): give KERNELS or MODEL, not both")
  endif()
  if(ARG_MODEL)
    bipedlqr_generate_kernels(${target}_kernels MODEL "${ARG_MODEL}" ${ARG_UNPARSED_ARGUMENTS} LIBRARY_ENTRY)
    set(ARG_KERNELS ${target}_kernels)
  elseif(NOT ARG_KERNELS)
    message(FATAL_ERROR "bipedlqr_add_model_library(${target}): KERNELS <target> or MODEL <link-table.toml> is required")
  elseif(ARG_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "bipedlqr_add_model_library(${target}): unexpected arguments with KERNELS: ${ARG_UNPARSED_ARGUMENTS}")
  endif()
  if(NOT TARGET ${ARG_KERNELS})
    message(FATAL_ERROR "bipedlqr_add_model_library(${target}): KERNELS ${ARG_KERNELS} is not a target")
  endif()
  get_target_property(entry ${ARG_KERNELS} BIPEDLQR_LIBRARY_ENTRY)
  if(NOT entry)
    message(FATAL_ERROR "bipedlqr_add_model_library(${target}): ${ARG_KERNELS} was generated without LIBRARY_ENTRY")
  endif()
  add_library(${target} MODULE "${entry}")
  target_link_libraries(${target} PRIVATE ${ARG_KERNELS})
  set_target_properties(${target} PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
  if(CMAKE_SYSTEM_NAME STREQUAL "Linux")
    target_link_options(${target} PRIVATE "LINKER:-Bsymbolic")
  endif()
endfunction()
