find_package(GTest REQUIRED)
include(GoogleTest)

set(ROTRAX_TEST_DATA_DIR ${CMAKE_CURRENT_SOURCE_DIR}/data)

# One precompiled header for every test (GoogleTest, gmock, Eigen and the standard headers they
# use), built once per build tree and reused by each test target with the same flags: about 30 %
# less compile time per test source (measured on 8 of them, user CPU: 44.4 s -> 31.4 s), which the
# CI pays twice (Release and ASan). Tests still include what they use; a target with its own
# DEFINES compiles without it (a PCH is valid only under the same macros).
add_library(rotrax_test_pch OBJECT ${CMAKE_CURRENT_SOURCE_DIR}/support/pch.cpp)
target_link_libraries(rotrax_test_pch PRIVATE rotrax::core GTest::gtest GTest::gmock rotrax_warnings)
target_compile_definitions(rotrax_test_pch PRIVATE
  ROTRAX_TEST_DATA_DIR="${ROTRAX_TEST_DATA_DIR}"
  ROTRAX_BINARY_DIR="${PROJECT_BINARY_DIR}"
  ROTRAX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_precompile_headers(rotrax_test_pch PRIVATE
  <gtest/gtest.h> <gmock/gmock.h> <Eigen/Core> <Eigen/Geometry>
  <algorithm> <array> <cmath> <cstdio> <functional> <map> <memory> <optional> <sstream> <string> <vector>)

# rotrax_add_test(NAME SOURCES a.cpp b.cpp LIBS rotrax::x [DEFINES X=1] [PREFIX p.])
# (PREFIX goes before every discovered test name: for a second build of the same test source.)
function(rotrax_add_test name)
  cmake_parse_arguments(T "" "PREFIX" "SOURCES;LIBS;DEFINES" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE rotrax::core GTest::gtest GTest::gmock GTest::gtest_main rotrax_warnings ${T_LIBS})
  target_compile_definitions(${name} PRIVATE
    ROTRAX_TEST_DATA_DIR="${ROTRAX_TEST_DATA_DIR}"
    ROTRAX_BINARY_DIR="${PROJECT_BINARY_DIR}"
    ROTRAX_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    ${T_DEFINES})
  if(NOT T_DEFINES)
    target_precompile_headers(${name} REUSE_FROM rotrax_test_pch)
  endif()
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
  gtest_discover_tests(${name} TEST_PREFIX "${T_PREFIX}" DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)
endfunction()

# The one allocation counter (tests/support/alloc_counter.hpp): linked by every allocation test,
# an object library so that its replacements of operator new and delete are always linked in.
add_library(rotrax_test_alloc_counter OBJECT ${CMAKE_CURRENT_SOURCE_DIR}/support/alloc_counter.cpp)
target_link_libraries(rotrax_test_alloc_counter PRIVATE rotrax_warnings)

if(ROTRAX_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_executable(rotrax_bench ${CMAKE_CURRENT_SOURCE_DIR}/bench/bench_math.cpp)
  target_link_libraries(rotrax_bench PRIVATE rotrax::core benchmark::benchmark benchmark::benchmark_main rotrax_warnings)
endif()

add_subdirectory(math)
add_subdirectory(plan)
add_subdirectory(config)
add_subdirectory(control)
add_subdirectory(app)
add_subdirectory(io)
add_subdirectory(integration)
add_subdirectory(run)
add_subdirectory(sim)
add_subdirectory(online)
add_subdirectory(stream)
if(ROTRAX_WITH_CAN)
  add_subdirectory(can)
endif()
if(ROTRAX_WITH_MODBUS)
  add_subdirectory(modbus)
endif()

# An outside project (tests/package) that plans, samples and runs a job on the sim backend, built
# against an install of this build tree (find_package with COMPONENTS) and with add_subdirectory.
add_test(NAME package_export_is_usable_from_an_outside_project
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/package/check.sh install ${PROJECT_BINARY_DIR}
          ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/package-check)
add_test(NAME package_add_subdirectory_leaves_the_parent_alone
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/package/check.sh subdir ${PROJECT_BINARY_DIR}
          ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/package-subdir)
set_tests_properties(package_export_is_usable_from_an_outside_project package_add_subdirectory_leaves_the_parent_alone
  PROPERTIES LABELS package)

# The tree follows .clang-format (clang-format-14, .ci/deps.sh).
add_test(NAME format_the_tree_follows_clang_format COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/format_check.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(format_the_tree_follows_clang_format PROPERTIES LABELS unit)
