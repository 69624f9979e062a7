# tests for plan: rotrax_add_test(...) lines
rotrax_add_test(rotrax_plan_bezier_reference_test SOURCES bezier_reference_test.cpp)
