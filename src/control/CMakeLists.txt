target_sources(rotrax_core PRIVATE  # runtime: clock, loop, statistics, log ring, real-time setup, signals
  ${CMAKE_CURRENT_SOURCE_DIR}/clock.cpp ${CMAKE_CURRENT_SOURCE_DIR}/loop.cpp ${CMAKE_CURRENT_SOURCE_DIR}/loop_stop.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/run_report.cpp ${CMAKE_CURRENT_SOURCE_DIR}/time_scale.cpp ${CMAKE_CURRENT_SOURCE_DIR}/scale_profile.cpp ${CMAKE_CURRENT_SOURCE_DIR}/stop_jerk.cpp ${CMAKE_CURRENT_SOURCE_DIR}/stats.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/log_ring.cpp ${CMAKE_CURRENT_SOURCE_DIR}/realtime.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/stop_signal.cpp)
target_sources(rotrax_core PRIVATE  # planner: fixed-rate sampler, mount joint mapping
  ${CMAKE_CURRENT_SOURCE_DIR}/sampler.cpp ${CMAKE_CURRENT_SOURCE_DIR}/sampler_source.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/sampler_brake.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/sampler_jerk_stop.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/jerk_stop_proof.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/joint_mapping.cpp)
