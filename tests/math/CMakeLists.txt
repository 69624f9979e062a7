# Orientation math (src/math): rotations, slerp, the 24 Euler conventions, against scipy's data.
rotrax_add_test(rotrax_math_rotation_test SOURCES rotation_test.cpp)
rotrax_add_test(rotrax_math_slerp_test SOURCES slerp_test.cpp)
rotrax_add_test(rotrax_math_euler_test SOURCES euler_test.cpp)
rotrax_add_test(rotrax_math_trig_kernels_test SOURCES trig_kernels_test.cpp)
rotrax_add_test(rotrax_math_euler_trig_test SOURCES euler_trig_test.cpp)
# The kernels and the Euler decomposition on the portable scalar fallback of rotrax/math/pair.hpp
# (ROTRAX_SCALAR_PAIR): euler.cpp is compiled into the test, so the library's SSE2 build of it is
# not linked.
rotrax_add_test(rotrax_math_trig_kernels_scalar_test PREFIX scalar_pair. DEFINES ROTRAX_SCALAR_PAIR
  SOURCES trig_kernels_test.cpp)
rotrax_add_test(rotrax_math_euler_scalar_test PREFIX scalar_pair. DEFINES ROTRAX_SCALAR_PAIR
  SOURCES euler_test.cpp ${PROJECT_SOURCE_DIR}/src/math/euler.cpp)
