# The rotrax command line (src/app): each command as a user runs it, text forms, documented defaults.
rotrax_add_test(rotrax_app_text_io_test SOURCES text_io_test.cpp LIBS rotrax_text_io)
rotrax_add_test(rotrax_app_convert_test SOURCES convert_test.cpp)
add_dependencies(rotrax_app_convert_test rotrax)
rotrax_add_test(rotrax_app_cli_plan_test SOURCES test_cli_plan.cpp)
add_dependencies(rotrax_app_cli_plan_test rotrax)
find_package(nlohmann_json 3.10 REQUIRED)
rotrax_add_test(rotrax_app_run_cli_test SOURCES run_cli_test.cpp LIBS nlohmann_json::nlohmann_json)
add_dependencies(rotrax_app_run_cli_test rotrax)

# rotrax convert against a live independent peer (Debian python3-scipy).
add_test(NAME convert_agrees_with_live_scipy
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/peer_scipy_convert.py $<TARGET_FILE:rotrax>)
set_tests_properties(convert_agrees_with_live_scipy PROPERTIES LABELS peer)

# Security and I/O integrity of the CLI (issue 16): injection, clobbered inputs, special files, I/O errors.
rotrax_add_test(rotrax_app_secio_cli_test SOURCES secio_cli_test.cpp)
add_dependencies(rotrax_app_secio_cli_test rotrax)
rotrax_add_test(rotrax_docs_defaults_test SOURCES docs_defaults_test.cpp LIBS rotrax::config)
# Hostile numbers: the documented bounds (README "Bounds") through check, plan, run and convert.
rotrax_add_test(rotrax_app_bounds_test SOURCES bounds_cli_test.cpp)
add_dependencies(rotrax_app_bounds_test rotrax)
# Peak resident memory of rotrax children (getrusage): the README's memory figures.
rotrax_add_test(rotrax_app_memory_test SOURCES memory_limits_test.cpp)
add_dependencies(rotrax_app_memory_test rotrax)
# The target stream of `rotrax run --targets` (issue 14): stdin and UDP on simulated time.
rotrax_add_test(rotrax_app_targets_cli_test SOURCES targets_cli_test.cpp LIBS nlohmann_json::nlohmann_json Eigen3::Eigen)
add_dependencies(rotrax_app_targets_cli_test rotrax rotrax-sim-target)
