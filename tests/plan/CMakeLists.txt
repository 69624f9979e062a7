# tests for plan: rotrax_add_test(...) lines
rotrax_add_test(rotrax_plan_bezier_reference_test SOURCES bezier_reference_test.cpp)
rotrax_add_test(rotrax_plan_trajectory_test SOURCES trajectory_test.cpp)
rotrax_add_test(rotrax_plan_plan_test SOURCES plan_test.cpp)
rotrax_add_test(rotrax_plan_sampler_test SOURCES sampler_test.cpp)
rotrax_add_test(rotrax_plan_sampler_allocation_test SOURCES sampler_allocation_test.cpp)
rotrax_add_test(rotrax_plan_amc_test SOURCES amc_test.cpp)
