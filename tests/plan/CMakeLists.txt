# The planner (src/plan): waypoints, timing, splines, certification, mocap input.
rotrax_add_test(rotrax_plan_bezier_reference_test SOURCES bezier_reference_test.cpp)
rotrax_add_test(rotrax_plan_trajectory_test SOURCES trajectory_test.cpp)
rotrax_add_test(rotrax_plan_c2_spline_test SOURCES c2_spline_test.cpp)
rotrax_add_test(rotrax_plan_c2_mocap_test SOURCES c2_mocap_test.cpp)
rotrax_add_test(rotrax_plan_c2_plan_test SOURCES c2_plan_test.cpp)
rotrax_add_test(rotrax_plan_plan_test SOURCES plan_test.cpp)
rotrax_add_test(rotrax_plan_amc_test SOURCES amc_test.cpp)
rotrax_add_test(rotrax_plan_eigen_baseline_test SOURCES eigen_baseline_test.cpp)
rotrax_add_test(rotrax_plan_decasteljau_test SOURCES decasteljau_test.cpp)
# The same test on the portable scalar fallback of rotrax/math/pair.hpp (ROTRAX_SCALAR_PAIR): the
# kernel is compiled into the test, so the library's SSE2 build of it is not linked.
rotrax_add_test(rotrax_plan_decasteljau_scalar_test PREFIX scalar_pair. DEFINES ROTRAX_SCALAR_PAIR
  SOURCES decasteljau_test.cpp ${PROJECT_SOURCE_DIR}/src/plan/decasteljau.cpp)
if(TARGET rotrax_bench)
  target_sources(rotrax_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../bench/bench_plan.cpp)
endif()
rotrax_add_test(rotrax_plan_peaks_test SOURCES peaks_test.cpp)
rotrax_add_test(rotrax_plan_interval_jet_test SOURCES interval_jet_test.cpp)
rotrax_add_test(rotrax_plan_certification_test SOURCES plan_certification_test.cpp)
rotrax_add_test(rotrax_plan_time_warp_test SOURCES time_warp_test.cpp)
rotrax_add_test(rotrax_plan_joint_timing_test SOURCES joint_timing_test.cpp)
rotrax_add_test(rotrax_plan_joint_bounds_test SOURCES joint_bounds_test.cpp)
rotrax_add_test(rotrax_plan_saturation_test SOURCES saturation_test.cpp LIBS rotrax::config)

# method c2 (ends: scipy) against a live independent peer (Debian python3-scipy's RotationSpline).
add_test(NAME c2_agrees_with_live_scipy_rotationspline
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/peer_scipy_rotationspline.py $<TARGET_FILE:rotrax>)
set_tests_properties(c2_agrees_with_live_scipy_rotationspline PROPERTIES LABELS peer)
rotrax_add_test(rotrax_plan_c2_bounds_test SOURCES c2_bounds_test.cpp)
