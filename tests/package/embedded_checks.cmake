# What rotrax as a subproject must leave alone in its parent (issue 11 item 6): the parent's build
# type, its warnings, and its tests and benchmarks. A failed check fails the configure step.
# check.sh configures the parent without a build type.
if(CMAKE_BUILD_TYPE OR "$CACHE{CMAKE_BUILD_TYPE}")
  message(FATAL_ERROR "rotrax set the parent's CMAKE_BUILD_TYPE to '$CACHE{CMAKE_BUILD_TYPE}'")
endif()
get_directory_property(_options COMPILE_OPTIONS)
if(_options OR NOT "${CMAKE_CXX_FLAGS}" STREQUAL "${_cxx_flags_before}")
  message(FATAL_ERROR "rotrax added compile options to the parent: '${_options}' '${CMAKE_CXX_FLAGS}'")
endif()
if(ROTRAX_BUILD_TESTS OR ROTRAX_BUILD_BENCHMARKS OR TARGET rotrax_bench OR TARGET rotrax_math_euler_test)
  message(FATAL_ERROR "rotrax built its tests or benchmarks as a subproject")
endif()
get_property(_subdirs DIRECTORY ${ROTRAX_SOURCE_DIR} PROPERTY SUBDIRECTORIES)
foreach(_d IN LISTS _subdirs)
  if(_d MATCHES "/tests(/|$)")
    message(FATAL_ERROR "rotrax added its test folder ${_d} to the parent")
  endif()
endforeach()
