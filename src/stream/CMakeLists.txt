target_sources(rotrax_core PRIVATE  # the target stream of `rotrax run --targets`: grammar, reader, loop input
  ${CMAKE_CURRENT_SOURCE_DIR}/target_line.cpp ${CMAKE_CURRENT_SOURCE_DIR}/target_reader.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/stream_input.cpp ${CMAKE_CURRENT_SOURCE_DIR}/target_follower.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/follower_jerk_stop.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/plan_store.cpp)
