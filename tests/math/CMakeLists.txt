# Orientation math (src/math): rotations, slerp, the 24 Euler conventions, against scipy's data.
rotrax_add_test(rotrax_math_rotation_test SOURCES rotation_test.cpp)
rotrax_add_test(rotrax_math_slerp_test SOURCES slerp_test.cpp)
rotrax_add_test(rotrax_math_euler_test SOURCES euler_test.cpp)
rotrax_add_test(rotrax_math_trig_kernels_test SOURCES trig_kernels_test.cpp)
rotrax_add_test(rotrax_math_euler_trig_test SOURCES euler_trig_test.cpp)
