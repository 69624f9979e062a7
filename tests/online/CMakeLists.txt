# Tests for the online generator (issue 14). The property test's count is divided by 20 under
# the sanitizers (ROTRAX_ONLINE_DIVISOR; ROTRAX_ONLINE_COUNT_DIVISOR overrides it at run time).
if(ROTRAX_SANITIZE)
  set(ROTRAX_ONLINE_DIVISOR 20)
else()
  set(ROTRAX_ONLINE_DIVISOR 1)
endif()
rotrax_add_test(rotrax_online_generator_property_test SOURCES generator_property_test.cpp)
target_compile_definitions(rotrax_online_generator_property_test PRIVATE ROTRAX_ONLINE_DIVISOR=${ROTRAX_ONLINE_DIVISOR})
rotrax_add_test(rotrax_online_generator_test SOURCES generator_test.cpp)
if(NOT ROTRAX_SANITIZE)  # ASan replaces operator new itself
  rotrax_add_test(rotrax_online_generator_allocation_test SOURCES generator_allocation_test.cpp)
endif()
if(TARGET rotrax_bench)
  target_sources(rotrax_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/bench/bench_online.cpp)
endif()
