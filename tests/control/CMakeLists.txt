# tests for control: rotrax_add_test(...) lines
rotrax_add_test(rotrax_control_servo_model_test SOURCES servo_model_test.cpp LIBS rotrax::sim)
rotrax_add_test(rotrax_control_stats_test SOURCES stats_test.cpp)
rotrax_add_test(rotrax_control_log_ring_test SOURCES log_ring_test.cpp)
rotrax_add_test(rotrax_control_loop_test SOURCES loop_test.cpp LIBS rotrax::sim)
if(TARGET rotrax_bench)
  target_sources(rotrax_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/bench/bench_loop.cpp)
  target_link_libraries(rotrax_bench PRIVATE rotrax::sim)
endif()
