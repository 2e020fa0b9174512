# What a target of a configured project links, from CMake's file API (any generator): included by
# run_consumer.cmake and ../consumer_runtime/run_consumer_runtime.cmake.
#
#   bipedlqr_request_codemodel(<binary dir>)   before configuring it
#   bipedlqr_link_libraries(<binary dir> <target> <out var>)   after: the link line's libraries
#                                                              (paths, -l flags), a list
#
# BIPEDLQR_RUNTIME_DEPENDENCIES: what the runtime's dependencies' libraries are called (regular
# expressions, lower case): a program on bipedlqr::runtime links each, the kernels alone none.
cmake_policy(VERSION 3.20)  # this file's functions: if() does not dereference quoted strings (CMP0054)
set(BIPEDLQR_RUNTIME_DEPENDENCIES nlopt sundials lapack blas tomlplusplus)

function(bipedlqr_request_codemodel bin)
  file(WRITE "${bin}/.cmake/api/v1/query/codemodel-v2" "")
endfunction()

function(bipedlqr_link_libraries bin target out)
  file(GLOB indices "${bin}/.cmake/api/v1/reply/index-*.json")
  if(NOT indices)
    message(FATAL_ERROR "link_line.cmake: no file-API reply in ${bin} (bipedlqr_request_codemodel before configuring)")
  endif()
  list(SORT indices)
  list(GET indices -1 index)
  file(READ "${index}" json)
  string(JSON codemodel GET "${json}" reply codemodel-v2 jsonFile)
  file(READ "${bin}/.cmake/api/v1/reply/${codemodel}" json)
  string(JSON ntargets LENGTH "${json}" configurations 0 targets)
  set(target_file "")
  set(i 0)
  while(i LESS ntargets)
    string(JSON name GET "${json}" configurations 0 targets ${i} name)
    if(name STREQUAL target)
      string(JSON target_file GET "${json}" configurations 0 targets ${i} jsonFile)
    endif()
    math(EXPR i "${i} + 1")
  endwhile()
  if(NOT target_file)
    message(FATAL_ERROR "link_line.cmake: the project in ${bin} has no target ${target}")
  endif()
  file(READ "${bin}/.cmake/api/v1/reply/${target_file}" json)
  string(JSON nfragments ERROR_VARIABLE no_link LENGTH "${json}" link commandFragments)
  if(no_link)
    message(FATAL_ERROR "link_line.cmake: ${target} has no link step: ${no_link}")
  endif()
  set(libraries "")
  set(i 0)
  while(i LESS nfragments)
    string(JSON role GET "${json}" link commandFragments ${i} role)
    if(role STREQUAL "libraries")
      string(JSON fragment GET "${json}" link commandFragments ${i} fragment)
      list(APPEND libraries "${fragment}")
    endif()
    math(EXPR i "${i} + 1")
  endwhile()
  set(${out} "${libraries}" PARENT_SCOPE)
endfunction()
