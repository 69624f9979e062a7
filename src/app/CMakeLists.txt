# The rotrax command line (CLI11): convert, plan, check, run, plot.
find_package(CLI11 REQUIRED)

# Text forms of numbers, quaternions and input rows (w,x,y,z order); used by the commands and
# their tests.
add_library(rotrax_text_io STATIC ${CMAKE_CURRENT_SOURCE_DIR}/text_io.cpp)
target_include_directories(rotrax_text_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rotrax_text_io PUBLIC Eigen3::Eigen rotrax::core PRIVATE rotrax_warnings)
target_compile_features(rotrax_text_io PUBLIC cxx_std_20)

add_executable(rotrax
  ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/cmd_convert.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/cmd_plan.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/cmd_check.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/cmd_run.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/cmd_plot.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/output_file.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/run_outputs.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/run_stream.cpp
)
target_link_libraries(rotrax PRIVATE rotrax::core rotrax::config rotrax_text_io CLI11::CLI11 rotrax_warnings)
find_package(nlohmann_json 3.10 REQUIRED)  # the run report (JSON)
target_link_libraries(rotrax PRIVATE nlohmann_json::nlohmann_json)
install(TARGETS rotrax RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
