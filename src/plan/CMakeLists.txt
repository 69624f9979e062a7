target_sources(rotrax_core PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/amc.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/c2_bounds.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/c2_spline.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/decasteljau.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/interval_jet.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/joint_bounds.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/joint_certify.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/joint_timing.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/plan.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/plan_p2p.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/peaks.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/time_warp.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/warp_passes.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/warp_peak.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/trajectory.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/trajectory_warp.cpp)
