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
rotrax_add_test(rotrax_online_window_test SOURCES window_test.cpp)
target_compile_definitions(rotrax_online_window_test PRIVATE ROTRAX_ONLINE_DIVISOR=${ROTRAX_ONLINE_DIVISOR})
rotrax_add_test(rotrax_online_stop_test SOURCES stop_test.cpp)
rotrax_add_test(rotrax_online_generator_allocation_test SOURCES generator_allocation_test.cpp LIBS rotrax_test_alloc_counter)
if(TARGET rotrax_bench)
  target_sources(rotrax_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/bench/bench_online.cpp)
endif()
# White box: the certificate's bound at single chart states (src/online/bound.hpp).
rotrax_add_test(rotrax_online_bound_test SOURCES bound_test.cpp)
target_include_directories(rotrax_online_bound_test PRIVATE ${PROJECT_SOURCE_DIR}/src/online)
# White box: the fallback's aimed brake (src/online/stop.hpp, aim_brake).
rotrax_add_test(rotrax_online_aim_test SOURCES aim_test.cpp)
target_include_directories(rotrax_online_aim_test PRIVATE ${PROJECT_SOURCE_DIR}/src/online)
