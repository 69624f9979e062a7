# libFuzzer targets (ROTRAX_FUZZ=ON, clang): one per parser and decoder. Build only these with
#   cmake --build B --target rotrax_fuzz
# and run them with tests/fuzz/run.sh SECONDS [B] (seeds: tests/fuzz/corpus/<target>, plus the
# test data; dictionaries: tests/fuzz/dict/<target>.dict).
add_custom_target(rotrax_fuzz)

function(rotrax_add_fuzz name)
  cmake_parse_arguments(F "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${F_SOURCES})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${name} PRIVATE ${F_LIBS})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)
  add_dependencies(rotrax_fuzz ${name})
endfunction()

set(APP ${PROJECT_SOURCE_DIR}/src/app)
find_package(CLI11 REQUIRED)  # the convert and plan commands are compiled in (as in src/app)
rotrax_add_fuzz(fuzz_job_yaml SOURCES fuzz_job_yaml.cpp LIBS rotrax::core rotrax::config)
rotrax_add_fuzz(fuzz_waypoints_csv SOURCES fuzz_waypoints_csv.cpp LIBS rotrax::core rotrax::config)
rotrax_add_fuzz(fuzz_amc SOURCES fuzz_amc.cpp LIBS rotrax::core)
rotrax_add_fuzz(fuzz_target_line SOURCES fuzz_target_line.cpp LIBS rotrax::core)
rotrax_add_fuzz(fuzz_convert SOURCES fuzz_convert.cpp ${APP}/cmd_convert.cpp ${APP}/output_file.cpp LIBS rotrax::core rotrax_text_io CLI11::CLI11)
rotrax_add_fuzz(fuzz_plan_at SOURCES fuzz_plan_at.cpp ${APP}/cmd_plan.cpp ${APP}/output_file.cpp
                LIBS rotrax::core rotrax::config rotrax_text_io CLI11::CLI11)
if(ROTRAX_WITH_CAN)
  rotrax_add_fuzz(fuzz_canopen SOURCES fuzz_canopen.cpp LIBS rotrax::can)
endif()
if(ROTRAX_WITH_MODBUS)
  rotrax_add_fuzz(fuzz_modbus_codec SOURCES fuzz_modbus_codec.cpp LIBS rotrax::modbus)
  # The simulated gimbal's request decoder alone (pure, no libmodbus context or socket).
  rotrax_add_fuzz(fuzz_gimbal_request SOURCES fuzz_gimbal_request.cpp ${PROJECT_SOURCE_DIR}/sim/modbus_gimbal/request.cpp)
  target_include_directories(fuzz_gimbal_request PRIVATE ${PROJECT_SOURCE_DIR}/sim/modbus_gimbal)
  # The whole simulated gimbal over TCP (framing, handler, device model, faults, libmodbus replies).
  rotrax_add_fuzz(fuzz_gimbal_server SOURCES fuzz_gimbal_server.cpp LIBS rotrax::sim_modbus)
endif()
